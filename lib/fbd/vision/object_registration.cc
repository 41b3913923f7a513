#include "fbd/vision/object_registration.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "fbd/core/stats.h"

namespace fbd::vision {

namespace {

cv::Matx22d rotation(double a) {
  return {std::cos(a), -std::sin(a), std::sin(a), std::cos(a)};
}

// Bilinear samples of `image` (CV_32F) at m·(x, y, 1) for every pixel of a
// patch of `size`, edges repeated. Exact weights: warpAffine rounds its
// sample positions to 1/32 px, a step the fit would lock onto.
cv::Mat sample(const cv::Mat& image, const cv::Matx23d& m, cv::Size size) {
  cv::Mat out(size, CV_32F);
  const double max_x = image.cols - 1.0, max_y = image.rows - 1.0;
  for (int y = 0; y < size.height; ++y) {
    float* o = out.ptr<float>(y);
    for (int x = 0; x < size.width; ++x) {
      const double u = std::clamp(m(0, 0) * x + m(0, 1) * y + m(0, 2), 0.0, max_x);
      const double v = std::clamp(m(1, 0) * x + m(1, 1) * y + m(1, 2), 0.0, max_y);
      const int x0 = std::min(static_cast<int>(u), image.cols - 2);
      const int y0 = std::min(static_cast<int>(v), image.rows - 2);
      const double fx = u - x0, fy = v - y0;
      const float* r0 = image.ptr<float>(y0);
      const float* r1 = image.ptr<float>(y0 + 1);
      o[x] = static_cast<float>((1 - fy) * ((1 - fx) * r0[x0] + fx * r0[x0 + 1]) +
                                fy * ((1 - fx) * r1[x0] + fx * r1[x0 + 1]));
    }
  }
  return out;
}

// Where the template's pixel (x, y) (top-left at `origin`) lands under the
// motion about `pivot`, as the map `sample` takes.
cv::Matx23d placement(const RigidMotion& m, const cv::Point2d& origin, const cv::Point2d& pivot) {
  const cv::Matx22d r = rotation(m.angle_rad);
  const cv::Vec2d t = r * cv::Vec2d(origin.x - pivot.x, origin.y - pivot.y) +
                      cv::Vec2d(pivot.x + m.shift.x, pivot.y + m.shift.y);
  return {r(0, 0), r(0, 1), t[0], r(1, 0), r(1, 1), t[1]};
}

// The object's appearance in one frame: its pixels in the box around the
// mask, weighted by the mask, and the point followed through the frames.
struct Reference {
  int frame = -1;
  cv::Rect box;  // the template, in working coordinates
  cv::Mat templ, weight;
  cv::Point2d pivot;     // the first reference's centre as seen in `frame`
  double angle_rad = 0;  // turned since the first reference
};

Reference make_reference(const std::vector<cv::Mat>& gray, int frame, const cv::Mat& mask,
                         const cv::Point2d& pivot, double angle_rad, int margin_px) {
  Reference r;
  r.frame = frame;
  const cv::Rect b = cv::boundingRect(mask);
  r.box = cv::Rect(b.x - margin_px, b.y - margin_px, b.width + 2 * margin_px,
                   b.height + 2 * margin_px) &
          cv::Rect(cv::Point(0, 0), mask.size());
  r.templ = gray[frame](r.box);
  mask(r.box).convertTo(r.weight, CV_32F, 1.0 / 255);
  r.pivot = pivot;
  r.angle_rad = angle_rad;
  return r;
}

// Vertex of the parabola through three samples, relative to the middle one.
double parabola_peak(double left, double mid, double right) {
  const double curvature = left - 2 * mid + right;
  if (!(curvature < 0)) return 0;
  return std::clamp(0.5 * (left - right) / curvature, -0.5, 0.5);
}

// Whole-pixel search (masked NCC) for the template's shift over a region
// covering every guess ± search_px, then the rigid fit from its peak.
// Returns the match's correlation (−1: none) and sets *motion.
double match(const cv::Mat& image, const Reference& ref, const std::vector<cv::Point2d>& guesses,
             double angle_guess, const RegistrationOptions& o, RigidMotion* motion) {
  // Smooth motion: the fit from the last step carried on lands at once (a
  // whole-pixel search costs more than the fit).
  *motion = RigidMotion{guesses.back(), angle_guess};
  const double quick = refine_motion(image, ref.templ, ref.weight, ref.box.tl(), ref.pivot, motion,
                                     o.max_iterations);
  if (quick >= o.reanchor_correlation && cv::norm(motion->shift - guesses.back()) < 0.5)
    return quick;
  cv::Point2d lo = guesses[0], hi = guesses[0];
  for (const cv::Point2d& g : guesses) {
    lo = cv::Point2d(std::min(lo.x, g.x), std::min(lo.y, g.y));
    hi = cv::Point2d(std::max(hi.x, g.x), std::max(hi.y, g.y));
  }
  const int x0 = static_cast<int>(std::floor(lo.x)) - o.search_px;
  const int y0 = static_cast<int>(std::floor(lo.y)) - o.search_px;
  const int x1 = static_cast<int>(std::ceil(hi.x)) + o.search_px;
  const int y1 = static_cast<int>(std::ceil(hi.y)) + o.search_px;
  const cv::Rect region =
      cv::Rect(ref.box.x + x0, ref.box.y + y0, ref.box.width + x1 - x0, ref.box.height + y1 - y0) &
      cv::Rect(cv::Point(0, 0), image.size());
  cv::Point2d start = guesses[0];
  if (region.width > ref.box.width && region.height > ref.box.height) {
    cv::Mat score;
    cv::matchTemplate(image(region), ref.templ, score, cv::TM_CCOEFF_NORMED, ref.weight);
    // A flat patch under the masked template divides by zero: NaN or ±inf,
    // which the peak's parabola would turn into a NaN position. A
    // correlation lies in [−1, 1]; anything else is no match.
    cv::patchNaNs(score, -1.0);
    score.setTo(-1.0, cv::abs(score) > 1.0 + 1e-3);
    double best = 0;
    cv::Point at;
    cv::minMaxLoc(score, nullptr, &best, nullptr, &at);
    cv::Point2d peak(at);
    if (at.x > 0 && at.x + 1 < score.cols)
      peak.x += parabola_peak(score.at<float>(at.y, at.x - 1), score.at<float>(at),
                              score.at<float>(at.y, at.x + 1));
    if (at.y > 0 && at.y + 1 < score.rows)
      peak.y += parabola_peak(score.at<float>(at.y - 1, at.x), score.at<float>(at),
                              score.at<float>(at.y + 1, at.x));
    start = peak + cv::Point2d(region.tl() - ref.box.tl());
  }
  motion->shift = start;
  motion->angle_rad = angle_guess;
  const double corr = refine_motion(image, ref.templ, ref.weight, ref.box.tl(), ref.pivot, motion,
                                    o.max_iterations);
  // A fit that left the searched span found some other match.
  const cv::Rect2d searched(x0 - 0.5, y0 - 0.5, x1 - x0 + 1.0, y1 - y0 + 1.0);
  if (corr < 0 || !searched.contains(motion->shift)) return -1;
  return corr;
}

}  // namespace

double refine_motion(const cv::Mat& image, const cv::Mat& templ, const cv::Mat& weight,
                     const cv::Point2d& origin, const cv::Point2d& pivot, RigidMotion* motion,
                     int max_iterations) {
  const int w = templ.cols, h = templ.rows;
  if (w < 2 || h < 2 || image.cols < 2 || image.rows < 2) return -1;
  const bool finite = std::isfinite(origin.x) && std::isfinite(origin.y) &&
                      std::isfinite(pivot.x) && std::isfinite(pivot.y) &&
                      std::isfinite(motion->shift.x) && std::isfinite(motion->shift.y) &&
                      std::isfinite(motion->angle_rad);
  if (!finite) return -1;  // sample() would read outside the image
  double gain = 1, offset = 0;
  for (int it = 0; it < max_iterations; ++it) {
    // The image under the template, one pixel wider all round for gradients.
    const cv::Mat patch =
        sample(image, placement(*motion, origin - cv::Point2d(1, 1), pivot), {w + 2, h + 2});
    const cv::Matx22d r = rotation(motion->angle_rad);
    const cv::Matx22d dr(-r(1, 0), -r(0, 0), r(0, 0), -r(1, 0));  // d rotation / d angle
    cv::Matx<double, 5, 5> normal = cv::Matx<double, 5, 5>::zeros();
    cv::Vec<double, 5> rhs = cv::Vec<double, 5>::all(0);
    double* nm = normal.val;
    for (int y = 0; y < h; ++y) {
      const float* wt = weight.ptr<float>(y);
      const float* t = templ.ptr<float>(y);
      const float* up = patch.ptr<float>(y);
      const float* p = patch.ptr<float>(y + 1);
      const float* down = patch.ptr<float>(y + 2);
      for (int x = 0; x < w; ++x) {
        if (wt[x] <= 0) continue;
        // The image gradient where the pixel lands (the patch is turned by r).
        const cv::Vec2d g = r * cv::Vec2d(0.5 * (p[x + 2] - p[x]), 0.5 * (down[x + 1] - up[x + 1]));
        const cv::Vec2d arm = dr * cv::Vec2d(origin.x + x - pivot.x, origin.y + y - pivot.y);
        const double j[5] = {g[0], g[1], g.dot(arm), -t[x], -1.0};
        const double res = p[x + 1] - gain * t[x] - offset;
        for (int a = 0; a < 5; ++a) {
          const double wj = wt[x] * j[a];
          rhs[a] += wj * res;
          for (int b = a; b < 5; ++b) nm[5 * a + b] += wj * j[b];
        }
      }
    }
    for (int a = 0; a < 5; ++a)
      for (int b = 0; b < a; ++b) nm[5 * a + b] = nm[5 * b + a];
    // A featureless disc does not show its turn: keep it from wandering.
    normal(2, 2) += 0.01 * (normal(0, 0) + normal(1, 1));
    cv::Vec<double, 5> step;
    if (!cv::solve(normal, -rhs, step, cv::DECOMP_CHOLESKY)) return -1;
    motion->shift += cv::Point2d(step[0], step[1]);
    motion->angle_rad += step[2];
    gain += step[3];
    offset += step[4];
    if (!std::isfinite(motion->shift.x) || !std::isfinite(motion->shift.y) ||
        !std::isfinite(motion->angle_rad))
      return -1;
    if (std::hypot(step[0], step[1]) < 1e-3 && std::abs(step[2]) < 1e-4) break;
  }
  // Weighted correlation of the template with the image where it now lies.
  const cv::Mat patch = sample(image, placement(*motion, origin, pivot), {w, h});
  double sw = 0, st = 0, sp = 0, stt = 0, spp = 0, stp = 0;
  for (int y = 0; y < h; ++y) {
    const float* wt = weight.ptr<float>(y);
    const float* t = templ.ptr<float>(y);
    const float* p = patch.ptr<float>(y);
    for (int x = 0; x < w; ++x) {
      sw += wt[x], st += wt[x] * t[x], sp += wt[x] * p[x];
      stt += wt[x] * t[x] * t[x], spp += wt[x] * p[x] * p[x], stp += wt[x] * t[x] * p[x];
    }
  }
  if (sw <= 0) return -1;
  const double vt = stt - st * st / sw, vp = spp - sp * sp / sw, c = stp - st * sp / sw;
  return vt > 0 && vp > 0 ? c / std::sqrt(vt * vp) : -1;
}

namespace {

// Where the anchor mask's template went in every frame (working
// coordinates), matched forwards and backwards from the anchor.
struct Followed {
  std::vector<cv::Point2d> point;  // the first reference's centre
  std::vector<bool> registered;
  std::vector<double> correlation, angle_rad;
};

Followed follow(const std::vector<cv::Mat>& gray, const std::vector<cv::Point2d>& centroid,
                int anchor, const cv::Mat& anchor_mask, const RegistrationOptions& o) {
  const int n = static_cast<int>(gray.size());
  Followed f;
  f.point.assign(n, cv::Point2d(0, 0));
  f.registered.assign(n, false);
  f.correlation.assign(n, 0.0);
  f.angle_rad.assign(n, 0.0);
  const Reference first =
      make_reference(gray, anchor, anchor_mask, centroid[anchor], 0.0, o.margin_px);
  const cv::Rect anchor_box = cv::boundingRect(anchor_mask);
  const double size_px = std::min(anchor_box.width, anchor_box.height);
  const double max_shift = o.max_shift_ratio * size_px;
  const double max_gap = std::max(2.0, o.max_centroid_gap_ratio * size_px);
  // Per frame, where the first reference's centre went (working coordinates).
  f.point[anchor] = centroid[anchor];
  f.registered[anchor] = true;
  f.correlation[anchor] = 1.0;

  for (int dir : {+1, -1}) {
    Reference ref = first;
    int last = anchor;            // the last frame matched
    RigidMotion last_motion;      // its motion from `ref`
    cv::Point2d last_step(0, 0);  // the centre's step per frame there
    for (int k = anchor + dir; k >= 0 && k < n; k += dir) {
      if (gray[k].empty()) continue;
      // Guesses: the masks' centroids (off by their jitter, but never by the
      // motion's change at a contact) and the last step carried on.
      auto register_k = [&](const Reference& r, RigidMotion* motion) {
        const cv::Point2d by_centroid = centroid[k] - centroid[r.frame];
        const cv::Point2d by_motion = last_motion.shift + last_step * std::abs(k - last);
        return match(gray[k], r, {by_centroid, by_motion}, last_motion.angle_rad, o, motion);
      };
      RigidMotion motion;
      double corr = register_k(ref, &motion);
      if ((corr < o.reanchor_correlation || cv::norm(motion.shift) > max_shift) &&
          last != ref.frame) {
        // Move the reference to the last frame matched (the first mask carried
        // along with the object) and try again.
        const cv::Matx22d r = rotation(f.angle_rad[last]);
        const cv::Vec2d t = cv::Vec2d(f.point[last].x, f.point[last].y) -
                            r * cv::Vec2d(first.pivot.x, first.pivot.y);
        const cv::Matx23d carry(r(0, 0), r(0, 1), t[0], r(1, 0), r(1, 1), t[1]);
        cv::Mat mask;
        cv::warpAffine(anchor_mask, mask, carry, anchor_mask.size(), cv::INTER_NEAREST);
        if (cv::countNonZero(mask) == 0) continue;
        ref = make_reference(gray, last, mask, f.point[last], f.angle_rad[last], o.margin_px);
        last_motion = RigidMotion{};
        corr = register_k(ref, &motion);
      }
      // Below the floor, or away from where the mask says the object is: the
      // frame keeps its centroid.
      if (corr < o.min_correlation || cv::norm(ref.pivot + motion.shift - centroid[k]) > max_gap)
        continue;
      f.point[k] = ref.pivot + motion.shift;
      f.angle_rad[k] = ref.angle_rad + motion.angle_rad;
      f.registered[k] = true;
      f.correlation[k] = corr;
      last_step = (f.point[k] - f.point[last]) / std::abs(k - last);
      last = k;
      last_motion = motion;
    }
  }
  return f;
}

// The template's pixels that move with the object. An automatic mask of a
// body that moves less than its size over the window holds the ground it
// sweeps or rests on as well; those pixels match best where they are, and
// in the template they pull every shift towards zero. Each mask pixel is
// kept where the frames, moved by the registered shifts, explain it better
// than the frames unmoved (only frames the object moved ≥ 0.3 px in tell).
// Empty when no frame tells.
cv::Mat moving_part(const std::vector<cv::Mat>& gray, int anchor, const cv::Mat& mask,
                    const Followed& f, double static_ratio) {
  constexpr double kMinShiftPx = 0.3;
  const cv::Mat& ref = gray[anchor];
  cv::Mat still = cv::Mat::zeros(ref.size(), CV_64F), moved = still.clone();
  bool told = false;
  for (int k = 0; k < static_cast<int>(gray.size()); ++k) {
    if (k == anchor || !f.registered[k] || gray[k].empty() ||
        cv::norm(f.point[k] - f.point[anchor]) < kMinShiftPx)
      continue;
    told = true;
    // Where each pixel went: turned with the object about its centre.
    const cv::Matx22d r = rotation(f.angle_rad[k] - f.angle_rad[anchor]);
    const cv::Vec2d t =
        cv::Vec2d(f.point[k].x, f.point[k].y) - r * cv::Vec2d(f.point[anchor].x, f.point[anchor].y);
    const cv::Mat went =
        sample(gray[k], cv::Matx23d(r(0, 0), r(0, 1), t[0], r(1, 0), r(1, 1), t[1]), ref.size());
    cv::accumulateSquare(gray[k] - ref, still);
    cv::accumulateSquare(went - ref, moved);
  }
  if (!told) return {};
  cv::Mat kept = (still >= static_ratio * moved) & (mask != 0);
  return kept;
}

}  // namespace

RegisteredTrack register_object(const std::vector<ObjectFrame>& frames,
                                const std::vector<bool>& valid, const RegistrationOptions& o) {
  const int n = static_cast<int>(frames.size());
  RegisteredTrack out;
  out.positions.assign(n, cv::Point2d(0, 0));
  out.registered.assign(n, false);
  out.correlation.assign(n, 0.0);
  out.angle_rad.assign(n, 0.0);
  // The working region: every box the object occupies, with room to search.
  cv::Rect area;
  std::vector<int> seen;
  std::vector<cv::Point2d> centroid(n);
  for (int i = 0; i < n; ++i) {
    if (!valid[i] || frames[i].mask.empty()) continue;
    centroid[i] = out.positions[i] = object_centroid(frames[i]);
    area |= object_bbox(frames[i]);
    seen.push_back(i);
  }
  if (seen.empty()) return out;
  const int pad = o.margin_px + o.search_px + 4;
  area = cv::Rect(area.x - pad, area.y - pad, area.width + 2 * pad, area.height + 2 * pad) &
         cv::Rect(cv::Point(0, 0), frames[seen[0]].bgr.size());
  const cv::Point2d tl(area.tl());
  for (int i : seen) centroid[i] -= tl;  // working coordinates from here on
  std::vector<cv::Mat> gray(n);
  for (int i : seen) {
    cv::Mat g;
    cv::cvtColor(frames[i].bgr(area), g, cv::COLOR_BGR2GRAY);
    g.convertTo(gray[i], CV_32F);
    if (o.blur_sigma_px > 0) cv::GaussianBlur(gray[i], gray[i], cv::Size(0, 0), o.blur_sigma_px);
  }
  // The first reference: the frame whose mask has the median area, the
  // likeliest to follow the object's own outline.
  std::vector<std::pair<int, int>> by_area;
  for (int i : seen) by_area.emplace_back(cv::countNonZero(frames[i].mask(area)), i);
  std::nth_element(by_area.begin(), by_area.begin() + by_area.size() / 2, by_area.end());
  const int anchor = by_area[by_area.size() / 2].second;
  cv::Mat anchor_mask;
  cv::dilate(frames[anchor].mask(area), anchor_mask, cv::Mat());
  Followed f = follow(gray, centroid, anchor, anchor_mask, o);
  for (int round = 0; round < o.layer_rounds; ++round) {
    const cv::Mat moving = moving_part(gray, anchor, anchor_mask, f, o.static_ratio);
    const int kept = moving.empty() ? 0 : cv::countNonZero(moving);
    const int had = cv::countNonZero(anchor_mask);
    // Too little left to register with: the mask stands as it is.
    if (kept == had || kept < std::max(12, had / 4)) break;
    anchor_mask = moving;
    f = follow(gray, centroid, anchor, anchor_mask, o);
  }
  const std::vector<cv::Point2d>& point = f.point;
  out.registered = f.registered;
  out.correlation = f.correlation;
  out.angle_rad = f.angle_rad;
  // The followed point is the first mask's centroid, off the object's centre
  // by that mask's error, and a turning object carries it round the centre.
  // The centre, in the first reference's frame: where the masks' centroids
  // put it on average, each turned back by its frame's angle.
  std::vector<double> dx, dy;
  for (int i : seen) {
    if (!out.registered[i]) continue;
    const cv::Vec2d d = rotation(out.angle_rad[i]).t() *
                        cv::Vec2d(centroid[i].x - point[i].x, centroid[i].y - point[i].y);
    dx.push_back(d[0]);
    dy.push_back(d[1]);
  }
  const cv::Vec2d offset(median(dx), median(dy));
  for (int i : seen) {
    if (!out.registered[i]) continue;
    const cv::Vec2d d = rotation(out.angle_rad[i]) * offset;
    out.positions[i] = point[i] + cv::Point2d(d[0], d[1]) + tl;
  }
  // A frame left out keeps its centroid, but on the registered track: the
  // two differ by a mask's error and a tumbling body's wander, a jump that
  // would read as a change of motion.
  for (int i : seen) {
    if (out.registered[i]) continue;
    std::vector<double> gx, gy;
    for (int j = std::max(0, i - o.fallback_frames); j <= std::min(n - 1, i + o.fallback_frames);
         ++j)
      if (out.registered[j]) {
        gx.push_back(out.positions[j].x - tl.x - centroid[j].x);
        gy.push_back(out.positions[j].y - tl.y - centroid[j].y);
      }
    if (!gx.empty()) out.positions[i] += cv::Point2d(median(gx), median(gy));
  }
  return out;
}

}  // namespace fbd::vision
