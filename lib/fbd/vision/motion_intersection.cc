#include "fbd/vision/motion_intersection.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <limits>
#include <opencv2/imgproc.hpp>
#include <optional>

#include "fbd/core/enum_names.h"
#include "fbd/core/error.h"
#include "fbd/core/stats.h"

namespace fbd::vision {

namespace {

// Contiguous frames around the contact where the object is seen.
std::vector<int> side_frames(const std::vector<ObjectFrame>& frames, int from, int step, int k) {
  std::vector<int> out;
  for (int j = from;
       j >= 0 && j < static_cast<int>(frames.size()) && static_cast<int>(out.size()) < k;
       j += step) {
    if (!object_in_view(frames[j])) break;
    out.push_back(j);
  }
  return out;
}

}  // namespace

constexpr EnumNames<TrackSource, 3> kTrackNames{{{TrackSource::kAuto, "auto"},
                                                 {TrackSource::kFlow, "flow"},
                                                 {TrackSource::kCentroid, "centroid"}}};
constexpr EnumNames<EventQuality, 3> kQualityNames{
    {{EventQuality::kGood, "good"}, {EventQuality::kFair, "fair"}, {EventQuality::kPoor, "poor"}}};

std::string to_string(TrackSource source) {
  return enum_name(kTrackNames, source);
}

TrackSource parse_track_source(const std::string& name) {
  return parse_enum(kTrackNames, name, "track source", "track");
}

std::string to_string(EventQuality quality) {
  return enum_name(kQualityNames, quality);
}

namespace {

EventQuality grade(int pixels, double inlier_share, double spread_s, double period_s) {
  if (pixels >= 30 && inlier_share >= 0.5 && spread_s < 0.25 * period_s) return EventQuality::kGood;
  if (pixels >= 10 && spread_s < 0.5 * period_s) return EventQuality::kFair;
  return EventQuality::kPoor;
}

// Moments of the object's mask per frame, computed once: the centroid path
// asks for the same frames several times (fit, dwell check, leading edge).
class MaskMoments {
 public:
  explicit MaskMoments(const std::vector<ObjectFrame>& frames)
      : frames_(frames), m_(frames.size()) {}
  const cv::Moments& at(int j) {
    if (!m_[j]) {
      const ObjectFrame& f = frames_[j];
      // Only the object's box: a full-frame scan per call dominated the cost.
      const cv::Rect box =
          object_bbox(f) & cv::Rect(cv::Point(0, 0), f.mask.empty() ? f.bgr.size() : f.mask.size());
      cv::Moments mo = box.empty() ? cv::Moments() : cv::moments(object_mask(f)(box), true);
      if (!box.empty()) {  // back to frame coordinates
        const double x = box.x, y = box.y;
        mo.m10 += x * mo.m00, mo.m01 += y * mo.m00;
      }
      m_[j] = mo;
    }
    return *m_[j];
  }
  // In frame j's own pixels (its rows are when it was read out).
  cv::Point2d raw_centroid(int j) {
    if (frames_[j].has_position()) return frames_[j].position;
    const cv::Moments& mo = at(j);
    return mo.m00 > 0 ? cv::Point2d(mo.m10 / mo.m00, mo.m01 / mo.m00) : object_centroid(frames_[j]);
  }
  // In the reference frame's pixels: the camera's own motion taken out.
  cv::Point2d centroid(int j) { return in_reference(frames_[j], raw_centroid(j)); }
  // The edge that leads along `dir` (unit): the centroid plus two standard
  // deviations along dir (an ellipse's semi-axis). Sub-pixel, unlike the
  // outermost mask pixel.
  cv::Point2d leading_edge(int j, const cv::Point2d& dir) {
    const cv::Moments& mo = at(j);
    if (mo.m00 <= 0) return centroid(j);
    const double var =
        (mo.mu20 * dir.x * dir.x + 2 * mo.mu11 * dir.x * dir.y + mo.mu02 * dir.y * dir.y) / mo.m00;
    return centroid(j) + 2.0 * std::sqrt(std::max(var, 0.0)) * dir;
  }

 private:
  const std::vector<ObjectFrame>& frames_;
  std::vector<std::optional<cv::Moments>> m_;
};

// The centroid in each frame of both sides, at the time its row was seen.
SplitSamples centroid_samples(MaskMoments& moments, const std::vector<int>& before,
                              const std::vector<int>& after,
                              const std::function<double(int, double)>& sample_tau) {
  SplitSamples pts;
  for (int j : before) {
    pts.pb.push_back(moments.centroid(j));
    pts.tb.push_back(sample_tau(j, moments.raw_centroid(j).y));
  }
  for (int j : after) {
    pts.pa.push_back(moments.centroid(j));
    pts.ta.push_back(sample_tau(j, moments.raw_centroid(j).y));
  }
  return pts;
}

// A soft body still on the surface in frame `mid`: it lies off both the
// motion before (frames `before`, nearest first) and the motion after
// (`after`, nearest first), on the surface's side, where a hard body's frame
// would lie on one of them. The contact then began when the leading edge of
// the motion before reached where it sits in `mid`. Returns that time (from
// the anchor frame) or NaN when `mid` is not in contact.
double dwell_contact_tau(MaskMoments& moments, int mid, const std::vector<int>& before,
                         const std::vector<int>& after, const FineOptions& options, double period,
                         const std::function<double(int, double)>& sample_tau) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  if (options.fit != FitModel::kShared || before.size() < 2 || after.size() < 2 ||
      before.size() + after.size() < 5)
    return nan;
  const SplitSamples pts = centroid_samples(moments, before, after, sample_tau);
  const Meeting m = meet(pts, options.fit, 0, 0, period);
  if (!m.ok) return nan;
  const cv::Point2d p_mid = moments.centroid(mid);
  const double tau_mid = sample_tau(mid, moments.raw_centroid(mid).y);
  cv::Point2d out = m.after.velocity(tau_mid) - m.before.velocity(tau_mid);  // off the surface
  if (cv::norm(out) <= 0) return nan;
  out *= 1.0 / cv::norm(out);
  // Off by more than the fit noise and a share of the step per frame (model
  // error grows with the frame period).
  const double step_px = cv::norm(m.before.velocity(tau_mid)) * period;
  const double tol = std::max({options.dwell_min_px, 3.0 * m.residual_px, 0.1 * step_px});
  if ((p_mid - m.before.at(tau_mid)).dot(out) < tol || (p_mid - m.after.at(tau_mid)).dot(out) < tol)
    return nan;
  // The leading edge's path before the contact, with the fitted acceleration.
  const cv::Point2d into = -out;
  const double accel = 2.0 * (m.before.x[2] * into.x + m.before.y[2] * into.y);
  std::vector<double> tau;
  std::vector<cv::Point2d> u;  // (leading-edge depth less the acceleration term, 0)
  for (int j : before) {
    const cv::Point2d q = moments.leading_edge(j, into);
    tau.push_back(sample_tau(j, q.y));
    u.emplace_back(q.dot(into) - 0.5 * accel * tau.back() * tau.back(), 0.0);
  }
  Path line;
  if (!fit_path(tau, u, 1, &line)) return nan;
  const cv::Point2d q_mid = moments.leading_edge(mid, into);
  const double u_mid = q_mid.dot(into);
  double miss = 0;
  const double t0 = minimise_on(
      [&](double t) { return std::abs(line.x[0] + line.x[1] * t + 0.5 * accel * t * t - u_mid); },
      tau.front(), sample_tau(mid, q_mid.y), &miss);
  if (miss > std::max(options.max_miss_px, tol)) return nan;
  return t0;
}

// A contact with a surface stops the motion into it: along the velocity
// jump (the impulse, out of the surface) the body approached before and, at
// the contact, does not go on into the surface after. `min_stop` is the
// share of the approach speed that must be taken away (1: all of it). The
// centroid of a spinning thin body wobbles and fakes velocity jumps in any
// direction, many of them smaller than the speed along them.
bool stops_the_approach(const Meeting& m, double min_stop) {
  double approach = 0, leave = 0;
  return impulse_speeds(m.before.velocity(m.tau), m.after.velocity(m.tau), &approach, &leave) &&
         approach > 0 && leave >= -(1.0 - min_stop) * approach;
}

// A landing: the body arrives in flight and stays on the surface, at rest
// or sliding along it. The motion before is the incoming path (with the
// steady acceleration), the motion after a line (a point with one sample);
// the contact is where they meet.
Meeting landing_meeting(const SplitSamples& pts, const cv::Point2d& steady_accel_px_s2, double lo,
                        double hi) {
  Meeting m;
  if (pts.pa.empty() || !fit_incoming_path(pts.tb, pts.pb, steady_accel_px_s2, &m.before)) return m;
  if (pts.pa.size() < 2 || !fit_path(pts.ta, pts.pa, 1, &m.after))
    m.after = Path{{pts.pa[0].x, 0, 0}, {pts.pa[0].y, 0, 0}};
  m.tau = minimise_on([&](double t) { return cv::norm(m.before.at(t) - m.after.at(t)); }, lo, hi,
                      &m.miss_px);
  m.speed_change_px_s = cv::norm(m.after.velocity(m.tau) - m.before.velocity(m.tau));
  m.residual_px = rms_residual(pts, m.before, m.after);
  m.ok = true;
  return m;
}

// The mask centroid as the one followed point (TrackSource::kCentroid).
FineResult centroid_event(const std::vector<ObjectFrame>& frames, MaskMoments& moments,
                          const CollisionWindow& window, const std::vector<int>& before,
                          const std::vector<int>& after, const FineOptions& options,
                          const std::function<double(int, double)>& sample_tau) {
  FineResult result;
  const int e = window.frame_before, s = window.frame_after;
  const double period = frames[s].t_s - frames[e].t_s;
  const SplitSamples pts = centroid_samples(moments, before, after, sample_tau);
  const double lo = pts.tb.front() - 0.5 * period, hi = pts.ta.front() + 0.5 * period;
  // Two readings of the frames after I_s: flight again (the shared fit; a
  // bounce, or a low hop whose slow steps the coarse stage took for rest) or
  // a landing (the body stays on the surface, still or sliding). The coarse
  // stage's guess stands unless the other explains the frames far better.
  bool rests = window.rests_after;
  Meeting m;
  const bool choose =
      options.fit == FitModel::kShared && pts.ta.size() >= 2 && pts.tb.size() + pts.ta.size() >= 5;
  const Meeting flight = !rests || choose ? meet(pts, options.fit, lo, hi, period) : Meeting{};
  const Meeting landing = rests || choose
                              ? landing_meeting(pts, window.steady_accel_px_s2, lo, pts.ta.front())
                              : Meeting{};
  if (rests) {
    m = landing;
    if (choose && flight.ok && (!m.ok || flight.residual_px < 0.5 * m.residual_px))
      m = flight, rests = false;
  } else {
    m = flight;
    if (choose && landing.ok && (!m.ok || landing.residual_px < 0.5 * m.residual_px))
      m = landing, rests = true;
  }
  if (!m.ok) return result.reason = "the centroid's motion cannot be fitted", result;
  const double speed_b =
      cv::norm(pts.pb.front() - pts.pb.back()) / std::max(1e-9, pts.tb.front() - pts.tb.back());
  if (m.tau < lo || m.tau > hi ||
      m.miss_px > std::max(options.max_miss_px, 0.2 * speed_b * period) ||
      (!rests && m.speed_change_px_s < options.min_change_ratio * speed_b))
    return result.reason = "the centroid's motions before and after do not meet near frames " +
                           std::to_string(e) + "-" + std::to_string(s),
           result;
  if (!stops_the_approach(m, options.min_normal_stop)) {
    return result.reason = "the centroid's change of motion near frames " + std::to_string(e) +
                           "-" + std::to_string(s) +
                           " leaves it moving on into the surface it would have met (not a "
                           "contact: a spinning body's outline?)",
           result;
  }
  const double tol = 0.1 * period;
  if (m.tau < pts.tb.front() - tol || m.tau > pts.ta.front() + tol) {
    result.shift = m.tau < pts.tb.front() ? -1 : +1;
    result.reason = "the motions meet outside the frames " + std::to_string(e) + "-" +
                    std::to_string(s) + " (the window is not this contact)";
    return result;
  }
  VideoEvent& ev = result.event;
  ev.t_video_s = frames[e].t_s + m.tau;
  ev.frame_before = e;
  ev.frame_after = s;
  if (!rests && options.find_dwell) {
    // Is I_s, or else I_e (a split one frame late), still on the surface?
    // Two frames more on each side than the fit needs, so that its residual
    // measures the centroid's noise (3 + 3 frames leave the shared fit one
    // degree of freedom, and a noisy thin body then looks soft).
    const int wide = options.k + 2;
    double t0 =
        dwell_contact_tau(moments, s, side_frames(frames, e, -1, wide),
                          side_frames(frames, s + 1, +1, wide), options, period, sample_tau);
    bool at_e = false;
    if (!std::isfinite(t0) && e >= 1) {
      t0 = dwell_contact_tau(moments, e, side_frames(frames, e - 1, -1, wide),
                             side_frames(frames, s, +1, wide), options, period, sample_tau);
      at_e = std::isfinite(t0);
    }
    if (std::isfinite(t0) && t0 < m.tau) {
      ev.t_video_s = frames[e].t_s + t0;
      ev.soft_contact = true;
      if (at_e) ev.frame_before = e - 1, ev.frame_after = e;
    }
  }
  // How far the meeting can slide: the fit residual over the change of velocity.
  ev.uncertainty_s = m.residual_px / std::max(m.speed_change_px_s, 1e-9);
  ev.track = TrackSource::kCentroid;
  ev.fit = options.fit;
  ev.pixels_used = 1;
  ev.inlier_share = 1.0;
  ev.rests_after = rests;
  if (ev.uncertainty_s < 0.1 * period) {
    ev.quality = EventQuality::kGood;
  } else if (ev.uncertainty_s < 0.25 * period) {
    ev.quality = EventQuality::kFair;
  } else {
    ev.quality = EventQuality::kPoor;
  }
  result.found = true;
  return result;
}

// The track auto picks: the centroid for exact masks, or when the object
// moves farther from the anchor than half its size (flow, anchored to I_e,
// must follow it k frames out); flow otherwise, and always for boxes.
TrackSource auto_track(const std::vector<ObjectFrame>& frames, MaskMoments& moments, int e,
                       const std::vector<int>& before, const std::vector<int>& after,
                       const FineOptions& options) {
  if (frames[e].mask.empty()) return TrackSource::kFlow;
  if (options.masks_exact) return TrackSource::kCentroid;
  const cv::Rect box = object_bbox(frames[e]);
  const double half_size = 0.5 * std::min(box.width, box.height);
  const cv::Point2d anchor = moments.centroid(e);
  double farthest = 0;
  for (const auto* side : {&before, &after})
    for (int j : *side) farthest = std::max(farthest, cv::norm(moments.centroid(j) - anchor));
  return farthest > half_size ? TrackSource::kCentroid : TrackSource::kFlow;
}

FineResult intersect_with(const std::vector<ObjectFrame>& frames, const CollisionWindow& window,
                          OpticalFlow& flow, const FineOptions& asked) {
  // A contact the coarse stage found with longer lines is followed as far.
  FineOptions requested = asked;
  requested.k = std::max(asked.k, window.side_frames);
  FineResult result;
  const int n = static_cast<int>(frames.size());
  const int e = window.frame_before, s = window.frame_after;
  if (e < 0 || s <= e || s >= n) throw_input_error("intersect_motion", "window outside the frames");
  if (requested.k < 2) throw_input_error("intersect_motion", "k must be at least 2", "k");
  auto fail = [&](const std::string& reason) {
    result.found = false;
    result.reason = reason;
    return result;
  };

  const std::vector<int> before = side_frames(frames, e, -1, requested.k);
  std::vector<int> after = side_frames(frames, s, +1, requested.k);
  if (after.empty()) return fail("the object is not seen after the contact");
  // Resolve auto: each track with the model it does best with (the shared
  // fit's extra parameter amplifies per-pixel flow noise).
  FineOptions options = requested;
  MaskMoments moments(frames);
  if (options.track == TrackSource::kAuto)
    options.track = auto_track(frames, moments, e, before, after, options);
  if (options.fit == FitModel::kAuto)
    options.fit = options.track == TrackSource::kCentroid ? FitModel::kShared : FitModel::kLinear;

  // Frames each side needs: a line needs 2, a parabola 3; the shared model
  // needs 5 samples in all, at least 2 on each side.
  const int need = options.fit == FitModel::kQuadratic ? 3 : 2;
  if (static_cast<int>(before.size()) < need)
    return fail("too few frames before the contact seen in full");
  if (!window.rests_after && static_cast<int>(after.size()) < need)
    return fail("too few frames after the contact seen in full");
  if (options.fit == FitModel::kShared && !window.rests_after && before.size() + after.size() < 5)
    return fail("too few frames around the contact seen in full (the shared fit needs 5)");

  const cv::Size frame_size = frames[e].bgr.size();
  const double t_ref = frames[e].t_s;
  const double period = frames[s].t_s - frames[e].t_s;
  const double row_time_s = options.readout_s / frame_size.height;
  // Sample time of a point seen at image row y in frame j.
  auto sample_tau = [&](int j, double y) {
    return frames[j].t_s - t_ref + 0.5 * options.exposure_s + row_time_s * y;
  };
  if (options.track == TrackSource::kCentroid)
    return centroid_event(frames, moments, window, before, after, options, sample_tau);

  if (window.rests_after) after.resize(1);  // the flow track takes the rest as given
  cv::Rect roi = object_bbox(frames[e]);
  for (int j : before) roi |= object_bbox(frames[j]);
  for (int j : after) roi |= object_bbox(frames[j]);
  roi = cv::Rect(roi.x - options.roi_margin_px, roi.y - options.roi_margin_px,
                 roi.width + 2 * options.roi_margin_px, roi.height + 2 * options.roi_margin_px) &
        cv::Rect(cv::Point(0, 0), frame_size);

  // Object pixels of the anchor frame, off its outline (flow there mixes in
  // the background).
  cv::Mat mask = object_mask(frames[e]);
  if (mask.empty() || cv::countNonZero(mask) == 0) return fail("empty object mask in I_e");
  cv::Mat inner;
  cv::erode(mask, inner, cv::Mat(), cv::Point(-1, -1), 1);
  if (cv::countNonZero(inner) >= 20) mask = inner;
  std::vector<cv::Point> pixels;
  cv::findNonZero(mask(roi), pixels);
  if (static_cast<int>(pixels.size()) > options.max_pixels) {
    const double stride = static_cast<double>(pixels.size()) / options.max_pixels;
    std::vector<cv::Point> kept;
    for (int i = 0; i < options.max_pixels; ++i)
      kept.push_back(pixels[static_cast<size_t>(i * stride)]);
    pixels.swap(kept);
  }

  // Flow from the anchor to every other frame of both sides.
  std::vector<int> others;
  for (int j : before)
    if (j != e) others.push_back(j);
  for (int j : after) others.push_back(j);
  std::vector<cv::Mat> flows(n);
  for (int j : others) flows[j] = flow.compute_roi(frames[e].bgr, frames[j].bgr, roi);

  // Where anchor pixel p is in frame j, in j's own pixels (its row gives the
  // sample time) and in the reference frame's (the camera's motion out).
  auto raw_position = [&](int j, const cv::Point& p) {
    cv::Point2d q(p.x + roi.x, p.y + roi.y);
    if (j != e) {
      const cv::Vec2f f = flows[j].at<cv::Vec2f>(p);
      q += cv::Point2d(f[0], f[1]);
    }
    return q;
  };

  // Each anchor pixel's samples on both sides, and a line through those
  // before the contact for its speed and direction there.
  struct Track : SplitSamples {
    Path path_b;
    double speed_b = 0;
  };
  std::vector<Track> tracks;
  tracks.reserve(pixels.size());
  const int degree_b = options.fit == FitModel::kQuadratic ? 2 : 1;
  for (const cv::Point& p : pixels) {
    Track tr;
    for (int j : before) {
      const cv::Point2d q = raw_position(j, p);
      tr.pb.push_back(in_reference(frames[j], q));
      tr.tb.push_back(sample_tau(j, q.y));
    }
    for (int j : after) {
      const cv::Point2d q = raw_position(j, p);
      tr.pa.push_back(in_reference(frames[j], q));
      tr.ta.push_back(sample_tau(j, q.y));
    }
    if (!fit_path(tr.tb, tr.pb, degree_b, &tr.path_b)) continue;
    tr.speed_b = cv::norm(tr.path_b.velocity(tr.tb.front()));
    // A pixel that does not move before the contact carries no timing.
    if (tr.speed_b * period * options.k < 0.9) continue;  // under 0.9 px over the k frames
    tracks.push_back(std::move(tr));
  }
  const int moving = static_cast<int>(tracks.size());
  // The contact side: anchor pixels farthest along the incoming motion. They
  // touch the surface first and stay on it while a soft body squashes.
  std::vector<char> front(tracks.size(), 1);
  cv::Point2d dir(0, 0);
  if (moving > 0) {
    std::vector<double> vx, vy, depth;
    for (const Track& tr : tracks) {
      const cv::Point2d v = tr.path_b.velocity(tr.tb.front());
      vx.push_back(v.x);
      vy.push_back(v.y);
    }
    dir = cv::Point2d(median(vx), median(vy));
    dir *= 1.0 / std::max(cv::norm(dir), 1e-12);
    for (const Track& tr : tracks) depth.push_back(tr.pb.front().dot(dir));
    std::vector<double> sorted = depth;
    std::sort(sorted.begin(), sorted.end());
    const double cut =
        sorted[static_cast<size_t>((1.0 - options.contact_side_share) * (sorted.size() - 1))];
    if (sorted.size() >= 25)
      for (size_t i = 0; i < tracks.size(); ++i) front[i] = depth[i] >= cut;
  }

  // A soft contact seen in I_s: the contact side in I_s lies deeper along the
  // incoming motion than the motion after it (frames after I_s) puts it, so
  // I_s is still on the surface and the motions' intersection would land
  // inside the contact, late by up to e·D/(1+e) for a contact of D.
  bool soft = false;
  if (!window.rests_after && options.detect_soft_contact && after.size() >= 3) {
    std::vector<double> excess, steps;
    for (size_t i = 0; i < tracks.size(); ++i) {
      if (!front[i]) continue;
      const Track& tr = tracks[i];
      Path later;
      const std::vector<double> tl(tr.ta.begin() + 1, tr.ta.end());
      const std::vector<cv::Point2d> pl(tr.pa.begin() + 1, tr.pa.end());
      if (!fit_path(tl, pl, 1, &later)) continue;
      // Free flight curves the path after I_s too: remove the miss a line
      // through two later frames has at I_s under the acceleration seen before.
      double bend = 0;
      Path curved;
      if (tr.tb.size() >= 3 && fit_path(tr.tb, tr.pb, 2, &curved)) {
        const double a_dir = 2 * (curved.x[2] * dir.x + curved.y[2] * dir.y);
        bend = 0.5 * a_dir * (tr.ta[0] - tr.ta[1]) * (tr.ta[0] - tr.ta[2]);
      }
      excess.push_back((tr.pa.front() - later.at(tr.ta.front())).dot(dir) - bend);
      steps.push_back(tr.speed_b * period);
    }
    if (excess.size() >= 5)
      soft =
          median(excess) > std::max(options.max_miss_px, options.soft_excess_ratio * median(steps));
  }
  const bool rest_rule = window.rests_after || soft;

  std::vector<double> times, tau_e_all, tau_s_all;
  times.reserve(tracks.size());
  int candidates = 0;  // pixels asked for a time
  for (size_t i = 0; i < tracks.size(); ++i) {
    const Track& tr = tracks[i];
    if (soft && !front[i]) continue;
    ++candidates;
    const double tau_e = tr.tb.front(), tau_s = tr.ta.front();
    const double lo = tau_e - 0.5 * period, hi = tau_s + 0.5 * period;
    Meeting m;
    if (rest_rule) {
      // Where the incoming motion reaches the contact side's place in I_s.
      const cv::Point2d rest = tr.pa.front();
      Path path_b;
      if (!fit_incoming_path(tr.tb, tr.pb, window.steady_accel_px_s2, &path_b)) continue;
      m.tau = minimise_on([&](double t) { return cv::norm(path_b.at(t) - rest); }, lo, tau_s,
                          &m.miss_px);
      m.ok = true;
    } else {
      m = meet(tr, options.fit, lo, hi, period);
    }
    if (!m.ok || m.tau <= lo + 1e-9 || m.tau >= hi - 1e-9) continue;  // the paths never meet here
    if (m.miss_px > std::max(options.max_miss_px, 0.2 * tr.speed_b * period)) continue;
    if (!rest_rule && m.speed_change_px_s < options.min_change_ratio * tr.speed_b) continue;
    times.push_back(m.tau);
    tau_e_all.push_back(tau_e);
    tau_s_all.push_back(tau_s);
  }
  if (moving == 0) return fail("no object pixel moves before the contact");
  if (times.size() < 5)
    return fail("the motions before and after do not intersect (" + std::to_string(times.size()) +
                " of " + std::to_string(candidates) + " moving pixels)");

  // argmin_t Σ|t − I_p| is the median; reject outliers by robust spread and redo.
  double med = median(times);
  std::vector<double> dev(times.size());
  for (size_t i = 0; i < times.size(); ++i) dev[i] = std::abs(times[i] - med);
  const double spread = std::max(1.4826 * median(dev), 1e-6);
  std::vector<double> inliers;
  for (double t : times)
    if (std::abs(t - med) <= options.outlier_mads * spread) inliers.push_back(t);
  med = median(inliers);
  for (size_t i = 0; i < inliers.size(); ++i) dev[i] = std::abs(inliers[i] - med);
  dev.resize(inliers.size());
  const double inlier_spread = 1.4826 * median(dev);

  // The contact must lie between the two frames of the window.
  const double tol = 0.1 * period;
  if (med < median(tau_e_all) - tol || med > median(tau_s_all) + tol) {
    result.shift = med < median(tau_e_all) ? -1 : +1;
    return fail("the motions meet outside the frames " + std::to_string(e) + "-" +
                std::to_string(s) + " (the window is not this contact)");
  }

  VideoEvent& ev = result.event;
  ev.t_video_s = t_ref + med;
  ev.uncertainty_s = inlier_spread;
  ev.frame_before = e;
  ev.frame_after = s;
  ev.flow_backend = flow.backend();
  ev.track = TrackSource::kFlow;
  ev.fit = options.fit;
  ev.pixels_used = static_cast<int>(inliers.size());
  ev.inlier_share = static_cast<double>(inliers.size()) / std::max(1, candidates);
  ev.rests_after = window.rests_after;
  ev.soft_contact = soft;
  ev.quality = grade(ev.pixels_used, ev.inlier_share, inlier_spread, period);
  result.found = true;
  return result;
}

// Whether every frame of the window's sides that shows the object has a
// refined position (ObjectFrame::position).
bool positions_around(const std::vector<ObjectFrame>& frames, const CollisionWindow& window,
                      int k) {
  const int n = static_cast<int>(frames.size());
  for (int j = std::max(0, window.frame_before - k + 1);
       j <= std::min(n - 1, window.frame_after + k - 1); ++j)
    if (object_in_view(frames[j]) && !frames[j].has_position()) return false;
  return true;
}

}  // namespace

FineResult intersect_motion(const std::vector<ObjectFrame>& frames, const CollisionWindow& window,
                            OpticalFlow& flow, const FineOptions& options) {
  FineResult result = intersect_with(frames, window, flow, options);
  // Flow (DIS) loses a motion of a fraction of a pixel per frame, which
  // registered positions (object_registration.h) still follow: where auto's
  // flow finds no contact in the window, they time it.
  const int k = std::max(options.k, window.side_frames);
  if (result.found || result.shift != 0 || options.track != TrackSource::kAuto ||
      !positions_around(frames, window, k))
    return result;
  FineOptions centroid = options;
  centroid.track = TrackSource::kCentroid;
  FineResult second = intersect_with(frames, window, flow, centroid);
  return second.found || second.shift != 0 ? second : result;
}

}  // namespace fbd::vision
