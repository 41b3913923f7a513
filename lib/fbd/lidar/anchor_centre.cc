#include "fbd/lidar/anchor_centre.h"

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>

#include "fbd/core/error.h"
#include "fbd/core/stats.h"

namespace fbd::lidar {
namespace {

using Eigen::Vector3d;

// Below this many points there is no telling legs from body: keep them all.
constexpr size_t kMinPointsForSlicing = 30;
// Slices are at least this thick and hold about this many points on average.
constexpr double kMinSliceThicknessM = 0.05;
constexpr double kPointsPerSlice = 8.0;
// A slice belongs to the body when its points per metre of width reach this
// fraction of the body's typical value: a tripod's three thin legs fill a
// fifth to a third of a slice as wide as the anchor, the anchor fills all.
constexpr double kBodyDensityFraction = 0.5;
// The centre comes from a low percentile of the per-point centre depths (the
// points on the front-most part of each slice), corrected for the noise.
constexpr double kFrontPercentile = 10.0;
constexpr double kFrontNoiseZ = 1.2816;  // standard normal quantile of 10 %

Vector3d vec(const Point3& p) {
  return {p[0], p[1], p[2]};
}
Point3 arr(const Vector3d& v) {
  return {v.x(), v.y(), v.z()};
}

struct Local {
  double u = 0, v = 0, h = 0;  // depth from the sensor, lateral, height above ground
};

struct Slice {
  size_t count = 0;
  double v_min = std::numeric_limits<double>::infinity();
  double v_max = -std::numeric_limits<double>::infinity();
  double width() const { return count ? v_max - v_min : 0.0; }
};

std::vector<Slice> slice(const std::vector<Local>& pts, double h0, double thickness, size_t bins,
                         std::vector<size_t>* bin_of) {
  std::vector<Slice> slices(bins);
  bin_of->resize(pts.size());
  for (size_t i = 0; i < pts.size(); ++i) {
    const size_t b =
        std::min(bins - 1, static_cast<size_t>(std::max(0.0, (pts[i].h - h0) / thickness)));
    (*bin_of)[i] = b;
    Slice& s = slices[b];
    ++s.count;
    s.v_min = std::min(s.v_min, pts[i].v);
    s.v_max = std::max(s.v_max, pts[i].v);
  }
  return slices;
}

// The lateral extent of n points spread evenly over a width falls short of it
// by a fraction 2 / (n + 1) on average; undo that.
double corrected_width(const Slice& s) {
  if (s.count < 3) return s.width();
  return s.width() * (s.count + 1.0) / (s.count - 1.0);
}

// Lowest height of the body: walk down from the typical slice while slices
// stay as densely filled as the body; what lies below is tripod or clutter.
double body_bottom(const std::vector<Local>& pts, double h_min, double h_max) {
  const double span = std::max(h_max - h_min, 1e-6);
  const double thickness = std::max(kMinSliceThicknessM, span * kPointsPerSlice / pts.size());
  const size_t bins = std::max<size_t>(1, static_cast<size_t>(std::ceil(span / thickness)));
  std::vector<size_t> bin_of;
  const std::vector<Slice> slices = slice(pts, h_min, thickness, bins, &bin_of);
  std::vector<double> density(bins, 0.0);
  for (size_t b = 0; b < bins; ++b) {
    if (slices[b].count) density[b] = slices[b].count / (slices[b].width() + thickness);
  }
  // The density the typical point sees (a weighted median): the anchor's front.
  std::vector<double> per_point(pts.size());
  for (size_t i = 0; i < pts.size(); ++i) per_point[i] = density[bin_of[i]];
  const double reference = median(per_point);
  size_t ref_bin = 0;
  double best = std::numeric_limits<double>::infinity();
  for (size_t b = 0; b < bins; ++b) {
    if (slices[b].count && std::abs(density[b] - reference) < best) {
      best = std::abs(density[b] - reference);
      ref_bin = b;
    }
  }
  size_t bottom = ref_bin;
  while (bottom > 0 && density[bottom - 1] >= kBodyDensityFraction * reference) --bottom;
  return h_min + bottom * thickness;
}

}  // namespace

AnchorCentre estimate_anchor_centre(const std::vector<Point3>& points_m,
                                    const std::array<double, 4>& ground_plane,
                                    const Point3& sensor_m, double range_noise_m,
                                    double ground_clearance_m) {
  if (points_m.empty()) throw_internal_error("anchor centre", "no points");
  const Vector3d n = Vector3d(ground_plane[0], ground_plane[1], ground_plane[2]).normalized();
  const double d = ground_plane[3];
  const Vector3d sensor = vec(sensor_m);

  Vector3d centroid = Vector3d::Zero();
  for (const Point3& p : points_m) centroid += vec(p);
  centroid /= static_cast<double>(points_m.size());

  // Horizontal axes: f along the ground from the sensor towards the anchor.
  Vector3d f = centroid - sensor;
  f -= f.dot(n) * n;
  if (f.norm() < 1e-9) f = n.unitOrthogonal();
  f.normalize();
  const Vector3d l = n.cross(f);

  std::vector<Local> pts(points_m.size());
  double h_min = std::numeric_limits<double>::infinity();
  double h_max = -h_min;
  for (size_t i = 0; i < points_m.size(); ++i) {
    const Vector3d p = vec(points_m[i]);
    pts[i] = {f.dot(p - sensor), l.dot(p - sensor), n.dot(p) + d};
    h_min = std::min(h_min, pts[i].h);
    h_max = std::max(h_max, pts[i].h);
  }

  if (pts.size() >= kMinPointsForSlicing) {
    const double bottom = body_bottom(pts, h_min, h_max);
    std::vector<Local> body;
    for (const Local& p : pts) {
      if (p.h >= bottom) body.push_back(p);
    }
    pts.swap(body);
  }

  double v_min = std::numeric_limits<double>::infinity(), v_max = -v_min;
  h_min = std::numeric_limits<double>::infinity();
  h_max = -h_min;
  for (const Local& p : pts) {
    v_min = std::min(v_min, p.v);
    v_max = std::max(v_max, p.v);
    h_min = std::min(h_min, p.h);
    h_max = std::max(h_max, p.h);
  }

  // Per-point centre depth: the point's depth plus half its slice's width.
  // Points on the front-most part of a slice give the centre, others lie behind it.
  const double span = std::max(h_max - h_min, 1e-6);
  const double thickness = std::max(kMinSliceThicknessM, span * kPointsPerSlice / pts.size());
  const size_t bins = std::max<size_t>(1, static_cast<size_t>(std::ceil(span / thickness)));
  std::vector<size_t> bin_of;
  const std::vector<Slice> slices = slice(pts, h_min, thickness, bins, &bin_of);
  Slice whole;
  whole.count = pts.size();
  whole.v_min = v_min;
  whole.v_max = v_max;
  // Width against height as a straight line through the slices (weighted by
  // their points): constant for a box, tapering for a cone, and far steadier
  // than any one slice's extent, whose noise would pull the front percentile.
  double sw = 0, sx = 0, sy = 0, sxx = 0, sxy = 0;
  size_t used_slices = 0;
  for (size_t b = 0; b < bins; ++b) {
    if (slices[b].count < 3) continue;
    const double x = h_min + (b + 0.5) * thickness, y = corrected_width(slices[b]);
    const double wgt = static_cast<double>(slices[b].count);
    sw += wgt;
    sx += wgt * x;
    sy += wgt * y;
    sxx += wgt * x * x;
    sxy += wgt * x * y;
    ++used_slices;
  }
  double width_at_mean = corrected_width(whole), slope = 0, mean_h = 0.5 * (h_min + h_max);
  if (used_slices >= 2) {
    mean_h = sx / sw;
    width_at_mean = sy / sw;
    const double var = sxx / sw - mean_h * mean_h;
    if (var > 1e-12) slope = (sxy / sw - mean_h * width_at_mean) / var;
  }
  const double max_width = corrected_width(whole);
  std::vector<double> centre_depth;
  centre_depth.reserve(pts.size());
  for (const Local& p : pts) {
    const double w = std::clamp(width_at_mean + slope * (p.h - mean_h), 0.0, max_width);
    centre_depth.push_back(p.u + 0.5 * w);
  }
  double u_c = percentile(centre_depth, kFrontPercentile);
  u_c += kFrontNoiseZ * range_noise_m;

  const double v_c = 0.5 * (v_min + v_max);
  // Standing on the floor: its lowest part went with the ground points.
  if (h_min <= 2.0 * ground_clearance_m) h_min = 0.0;
  const double h_c = 0.5 * (h_min + h_max);
  // p = sensor + u f + v l + (height above ground − sensor height) n
  const double sensor_h = n.dot(sensor) + d;
  AnchorCentre out;
  const Vector3d ground_point = sensor + u_c * f + v_c * l - sensor_h * n;
  out.foot_m = arr(ground_point);
  out.center_m = arr(ground_point + h_c * n);
  out.height_m = h_c;
  out.body_points = pts.size();
  return out;
}

}  // namespace fbd::lidar
