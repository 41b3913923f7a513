#include "fbd/vision/motion_intersection.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "fbd/core/error.h"

namespace fbd::vision {

namespace {

// A pixel's position over time near the contact: x(τ), y(τ) as polynomials
// in τ = t − t_ref of degree 1 or 2.
struct Path {
  std::array<double, 3> x{}, y{};
  cv::Point2d at(double tau) const {
    return {x[0] + tau * (x[1] + tau * x[2]), y[0] + tau * (y[1] + tau * y[2])};
  }
};

// Least-squares polynomial of `degree` through (tau, v); false when singular.
bool fit_poly(const std::vector<double>& tau, const std::vector<double>& v, int degree,
              std::array<double, 3>* coef) {
  const int m = degree + 1;
  double ata[3][3] = {}, atb[3] = {};
  for (size_t i = 0; i < tau.size(); ++i) {
    double pw[3] = {1.0, tau[i], tau[i] * tau[i]};
    for (int r = 0; r < m; ++r) {
      atb[r] += pw[r] * v[i];
      for (int c = 0; c < m; ++c) ata[r][c] += pw[r] * pw[c];
    }
  }
  cv::Mat a(m, m, CV_64F), b(m, 1, CV_64F), x;
  for (int r = 0; r < m; ++r) {
    b.at<double>(r) = atb[r];
    for (int c = 0; c < m; ++c) a.at<double>(r, c) = ata[r][c];
  }
  if (!cv::solve(a, b, x, cv::DECOMP_CHOLESKY)) return false;
  *coef = {0, 0, 0};
  for (int r = 0; r < m; ++r) (*coef)[r] = x.at<double>(r);
  return true;
}

bool fit_path(const std::vector<double>& tau, const std::vector<cv::Point2d>& p, int degree,
              Path* path) {
  std::vector<double> xs(p.size()), ys(p.size());
  for (size_t i = 0; i < p.size(); ++i) {
    xs[i] = p[i].x;
    ys[i] = p[i].y;
  }
  return fit_poly(tau, xs, degree, &path->x) && fit_poly(tau, ys, degree, &path->y);
}

// argmin over [lo, hi] of dist(τ): a coarse scan, then golden-section refinement.
template <typename Dist>
double minimise(Dist dist, double lo, double hi, double* best_dist) {
  constexpr int kScan = 32;
  double best_tau = lo, best = dist(lo);
  for (int i = 1; i <= kScan; ++i) {
    const double tau = lo + (hi - lo) * i / kScan;
    const double d = dist(tau);
    if (d < best) best = d, best_tau = tau;
  }
  const double step = (hi - lo) / kScan;
  double a = std::max(lo, best_tau - step), b = std::min(hi, best_tau + step);
  const double g = 0.5 * (std::sqrt(5.0) - 1.0);
  double c = b - g * (b - a), d = a + g * (b - a);
  double fc = dist(c), fd = dist(d);
  for (int it = 0; it < 40; ++it) {
    if (fc < fd) {
      b = d, d = c, fd = fc, c = b - g * (b - a), fc = dist(c);
    } else {
      a = c, c = d, fc = fd, d = a + g * (b - a), fd = dist(d);
    }
  }
  const double tau = 0.5 * (a + b);
  const double f = dist(tau);
  if (f < best) best = f, best_tau = tau;
  *best_dist = best;
  return best_tau;
}

double median_of(std::vector<double> v) {
  const size_t mid = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + mid, v.end());
  if (v.size() % 2 == 1) return v[mid];
  const double hi = v[mid];
  return 0.5 * (hi + *std::max_element(v.begin(), v.begin() + mid));
}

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

std::string to_string(FitModel model) {
  return model == FitModel::kLinear ? "linear" : "quadratic";
}

FitModel parse_fit_model(const std::string& name) {
  if (name == "linear") return FitModel::kLinear;
  if (name == "quadratic") return FitModel::kQuadratic;
  throw_input_error(name, "unknown fit model (valid: linear, quadratic)", "fit");
}

std::string to_string(EventQuality quality) {
  switch (quality) {
    case EventQuality::kGood:
      return "good";
    case EventQuality::kFair:
      return "fair";
    case EventQuality::kPoor:
      return "poor";
  }
  return "poor";
}

FineResult intersect_motion(const std::vector<ObjectFrame>& frames, const CollisionWindow& window,
                            OpticalFlow& flow, const FineOptions& options) {
  FineResult result;
  const int n = static_cast<int>(frames.size());
  const int e = window.frame_before, s = window.frame_after;
  if (e < 0 || s <= e || s >= n) throw_input_error("intersect_motion", "window outside the frames");
  if (options.k < 2) throw_input_error("intersect_motion", "k must be at least 2", "k");
  const int degree = options.fit == FitModel::kLinear ? 1 : 2;
  auto fail = [&](const std::string& reason) {
    result.found = false;
    result.reason = reason;
    return result;
  };

  const std::vector<int> before = side_frames(frames, e, -1, options.k);
  const std::vector<int> after = side_frames(frames, s, +1, window.rests_after ? 1 : options.k);
  if (static_cast<int>(before.size()) < degree + 1)
    return fail("too few frames before the contact seen in full");
  if (!window.rests_after && static_cast<int>(after.size()) < degree + 1)
    return fail("too few frames after the contact seen in full");
  if (after.empty()) return fail("the object is not seen after the contact");

  const cv::Size frame_size = frames[e].bgr.size();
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

  const double t_ref = frames[e].t_s;
  const double period = frames[s].t_s - frames[e].t_s;
  const double row_time_s = options.readout_s / frame_size.height;
  // Sample time of a pixel seen at image row y in frame j.
  auto sample_tau = [&](int j, double y) {
    return frames[j].t_s - t_ref + 0.5 * options.exposure_s + row_time_s * y;
  };
  auto position = [&](int j, const cv::Point& p) {
    cv::Point2d q(p.x + roi.x, p.y + roi.y);
    if (j != e) {
      const cv::Vec2f f = flows[j].at<cv::Vec2f>(p);
      q += cv::Point2d(f[0], f[1]);
    }
    return q;
  };

  // Each anchor pixel's samples on both sides and its fit before the contact.
  struct Track {
    std::vector<double> tb, ta;
    std::vector<cv::Point2d> pb, pa;
    Path path_b;
    double speed_b = 0;
  };
  std::vector<Track> tracks;
  tracks.reserve(pixels.size());
  for (const cv::Point& p : pixels) {
    Track tr;
    for (int j : before) {
      tr.pb.push_back(position(j, p));
      tr.tb.push_back(sample_tau(j, tr.pb.back().y));
    }
    for (int j : after) {
      tr.pa.push_back(position(j, p));
      tr.ta.push_back(sample_tau(j, tr.pa.back().y));
    }
    if (!fit_path(tr.tb, tr.pb, degree, &tr.path_b)) continue;
    const double tau_e = tr.tb.front();
    tr.speed_b = std::hypot(tr.path_b.x[1] + 2 * tr.path_b.x[2] * tau_e,
                            tr.path_b.y[1] + 2 * tr.path_b.y[2] * tau_e);
    // A pixel that does not move before the contact carries no timing.
    if (tr.speed_b * period < 0.3) continue;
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
      vx.push_back(tr.path_b.x[1] + 2 * tr.path_b.x[2] * tr.tb.front());
      vy.push_back(tr.path_b.y[1] + 2 * tr.path_b.y[2] * tr.tb.front());
    }
    dir = cv::Point2d(median_of(vx), median_of(vy));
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
      soft = median_of(excess) >
             std::max(options.max_miss_px, options.soft_excess_ratio * median_of(steps));
  }
  const bool rest_rule = window.rests_after || soft;

  std::vector<double> times, tau_e_all, tau_s_all;
  times.reserve(tracks.size());
  int candidates = 0;  // pixels asked for a time
  for (size_t i = 0; i < tracks.size(); ++i) {
    const Track& tr = tracks[i];
    if (soft && !front[i]) continue;
    ++candidates;
    const Path& path_b = tr.path_b;
    const double speed_b = tr.speed_b;
    const double tau_e = tr.tb.front(), tau_s = tr.ta.front();
    const double lo = tau_e - 0.5 * period, hi = tau_s + 0.5 * period;
    double miss = 0, tau = 0;
    if (rest_rule) {
      // Where the incoming motion reaches the contact side's place in I_s.
      const cv::Point2d rest = tr.pa.front();
      tau = minimise([&](double t) { return cv::norm(path_b.at(t) - rest); }, lo, tau_s, &miss);
    } else {
      Path path_a;
      if (!fit_path(tr.ta, tr.pa, degree, &path_a)) continue;
      tau =
          minimise([&](double t) { return cv::norm(path_b.at(t) - path_a.at(t)); }, lo, hi, &miss);
    }
    if (tau <= lo + 1e-9 || tau >= hi - 1e-9) continue;  // the paths never meet here
    if (miss > std::max(options.max_miss_px, 0.2 * speed_b * period)) continue;
    times.push_back(tau);
    tau_e_all.push_back(tau_e);
    tau_s_all.push_back(tau_s);
  }
  if (moving == 0) return fail("no object pixel moves before the contact");
  if (times.size() < 5)
    return fail("the motions before and after do not intersect (" + std::to_string(times.size()) +
                " of " + std::to_string(candidates) + " moving pixels)");

  // argmin_t Σ|t − I_p| is the median; reject outliers by robust spread and redo.
  double med = median_of(times);
  std::vector<double> dev(times.size());
  for (size_t i = 0; i < times.size(); ++i) dev[i] = std::abs(times[i] - med);
  const double spread = std::max(1.4826 * median_of(dev), 1e-6);
  std::vector<double> inliers;
  for (double t : times)
    if (std::abs(t - med) <= options.outlier_mads * spread) inliers.push_back(t);
  med = median_of(inliers);
  for (size_t i = 0; i < inliers.size(); ++i) dev[i] = std::abs(inliers[i] - med);
  dev.resize(inliers.size());
  const double inlier_spread = 1.4826 * median_of(dev);

  // The contact must lie between the two frames of the window.
  const double tol = 0.1 * period;
  if (med < median_of(tau_e_all) - tol || med > median_of(tau_s_all) + tol)
    return fail("the motions meet outside the frames " + std::to_string(e) + "-" +
                std::to_string(s) + " (the window is not this contact)");

  VideoEvent& ev = result.event;
  ev.t_video_s = t_ref + med;
  ev.uncertainty_s = inlier_spread;
  ev.frame_before = e;
  ev.frame_after = s;
  ev.flow_backend = flow.backend();
  ev.pixels_used = static_cast<int>(inliers.size());
  ev.inlier_share = static_cast<double>(inliers.size()) / std::max(1, candidates);
  ev.rests_after = window.rests_after;
  ev.soft_contact = soft;
  if (ev.pixels_used >= 30 && ev.inlier_share >= 0.5 && inlier_spread < 0.25 * period) {
    ev.quality = EventQuality::kGood;
  } else if (ev.pixels_used >= 10 && inlier_spread < 0.5 * period) {
    ev.quality = EventQuality::kFair;
  } else {
    ev.quality = EventQuality::kPoor;
  }
  result.found = true;
  return result;
}

}  // namespace fbd::vision
