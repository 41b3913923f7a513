#include "fbd/sim/livox_scan.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include "fbd/core/error.h"
#include "fbd/core/math_constants.h"

namespace fbd::sim {
namespace {

using Eigen::Vector3d;
constexpr double kNoHit = std::numeric_limits<double>::infinity();
constexpr double kMinT = 1e-9;
constexpr size_t kPointsPerPackage = 96;

Vector3d vec(const Vec3& v) {
  return {v[0], v[1], v[2]};
}

// Livox order: R = Rz(yaw) Ry(pitch) Rx(roll).
Eigen::Matrix3d rotation(double roll_deg, double pitch_deg, double yaw_deg) {
  return (Eigen::AngleAxisd(yaw_deg * kRadPerDeg, Vector3d::UnitZ()) *
          Eigen::AngleAxisd(pitch_deg * kRadPerDeg, Vector3d::UnitY()) *
          Eigen::AngleAxisd(roll_deg * kRadPerDeg, Vector3d::UnitX()))
      .toRotationMatrix();
}

struct Ray {
  Vector3d origin;
  Vector3d dir;  // unit
};

double hit_plane(const Ray& ray, const Vector3d& point, const Vector3d& normal) {
  const double denom = normal.dot(ray.dir);
  if (std::abs(denom) < 1e-12) return kNoHit;
  const double t = normal.dot(point - ray.origin) / denom;
  return t > kMinT ? t : kNoHit;
}

double hit_panel(const Ray& ray, const ScanPanel& p) {
  if (std::abs(ray.dir.x()) < 1e-12) return kNoHit;
  const double t = (p.x_m - ray.origin.x()) / ray.dir.x();
  if (!(t > kMinT)) return kNoHit;
  const double y = ray.origin.y() + t * ray.dir.y(), z = ray.origin.z() + t * ray.dir.z();
  const bool inside = p.disc ? std::hypot(y - p.y_m, z - p.z_m) <= p.radius_m
                             : y >= p.y0_m && y <= p.y1_m && z >= p.z0_m && z <= p.z1_m;
  return inside ? t : kNoHit;
}

// Slab test from `lo` to `hi` in the ray's own frame.
double hit_slabs(const Vector3d& o, const Vector3d& d, const Vector3d& lo, const Vector3d& hi) {
  double t_near = -kNoHit, t_far = kNoHit;
  for (int i = 0; i < 3; ++i) {
    if (std::abs(d[i]) < 1e-12) {
      if (o[i] < lo[i] || o[i] > hi[i]) return kNoHit;
      continue;
    }
    double t0 = (lo[i] - o[i]) / d[i];
    double t1 = (hi[i] - o[i]) / d[i];
    if (t0 > t1) std::swap(t0, t1);
    t_near = std::max(t_near, t0);
    t_far = std::min(t_far, t1);
    if (t_near > t_far) return kNoHit;
  }
  if (t_near > kMinT) return t_near;
  return t_far > kMinT ? t_far : kNoHit;  // origin inside the box
}

// Slab test in the box's own frame.
double hit_box(const Ray& ray, const ScanAnchor& a) {
  const Eigen::Matrix3d to_local = rotation(0, 0, a.yaw_deg).transpose();
  const Vector3d half(0.5 * a.size_m[0], 0.5 * a.size_m[1], 0.5 * a.size_m[2]);
  return hit_slabs(to_local * (ray.origin - vec(a.center_m)), to_local * ray.dir, -half, half);
}

// Upright cone: apex on top, base disk at the bottom of its bounding box.
double hit_cone(const Ray& ray, const ScanAnchor& a) {
  const double radius = 0.5 * a.size_m[0];
  const double height = a.size_m[2];
  const Vector3d apex = vec(a.center_m) + Vector3d(0, 0, 0.5 * height);
  const double base_z = apex.z() - height;
  const double k2 = (radius / height) * (radius / height);
  const Vector3d w = ray.origin - apex;
  const Vector3d& d = ray.dir;
  // x² + y² = k² z² about the apex, restricted to the part below it.
  const double qa = d.x() * d.x() + d.y() * d.y() - k2 * d.z() * d.z();
  const double qb = 2.0 * (w.x() * d.x() + w.y() * d.y() - k2 * w.z() * d.z());
  const double qc = w.x() * w.x() + w.y() * w.y() - k2 * w.z() * w.z();
  double best = kNoHit;
  auto consider = [&](double t) {
    if (t <= kMinT || t >= best) return;
    const double z = ray.origin.z() + t * d.z();
    if (z <= apex.z() && z >= base_z) best = t;
  };
  if (std::abs(qa) > 1e-12) {
    const double disc = qb * qb - 4 * qa * qc;
    if (disc >= 0) {
      const double s = std::sqrt(disc);
      consider((-qb - s) / (2 * qa));
      consider((-qb + s) / (2 * qa));
    }
  } else if (std::abs(qb) > 1e-12) {
    consider(-qc / qb);
  }
  const double t_base = hit_plane(ray, Vector3d(0, 0, base_z), Vector3d::UnitZ());
  if (t_base < best) {
    const Vector3d p = ray.origin + t_base * d;
    if (std::hypot(p.x() - apex.x(), p.y() - apex.y()) <= radius) best = t_base;
  }
  return best;
}

// A finite cylinder of radius r along segment a→b (no end caps: legs are thin).
double hit_leg(const Ray& ray, const Vector3d& a, const Vector3d& b, double r) {
  const Vector3d axis = b - a;
  const double length = axis.norm();
  const Vector3d u = axis / length;
  const Vector3d w = ray.origin - a;
  const Vector3d dp = ray.dir - ray.dir.dot(u) * u;
  const Vector3d wp = w - w.dot(u) * u;
  const double qa = dp.squaredNorm();
  if (qa < 1e-14) return kNoHit;
  const double qb = 2 * wp.dot(dp);
  const double qc = wp.squaredNorm() - r * r;
  const double disc = qb * qb - 4 * qa * qc;
  if (disc < 0) return kNoHit;
  const double s = std::sqrt(disc);
  for (double t : {(-qb - s) / (2 * qa), (-qb + s) / (2 * qa)}) {
    if (t <= kMinT) continue;
    const double along = (w + t * ray.dir).dot(u);
    if (along >= 0 && along <= length) return t;
  }
  return kNoHit;
}

struct Hit {
  double range_m = kNoHit;
  ScanSurface surface = ScanSurface::kNone;
  uint8_t reflectivity = 0;
};

class SceneCaster {
 public:
  explicit SceneCaster(const ScanScene& scene) : scene_(scene) {
    if (!scene.anchor || !scene.anchor->on_tripod) return;
    const ScanAnchor& a = *scene.anchor;
    const Vector3d c = vec(a.center_m);
    const double underside = c.z() - 0.5 * a.size_m[2];
    const double top_spread = 0.25 * std::min(a.size_m[0], a.size_m[1]);
    for (int k = 0; k < 3; ++k) {
      const double angle = 2 * kPi * k / 3 + a.yaw_deg * kRadPerDeg;
      const Vector3d dir(std::cos(angle), std::sin(angle), 0);
      legs_.push_back({c + top_spread * dir + Vector3d(0, 0, underside - c.z()),
                       c + a.leg_spread_m * dir + Vector3d(0, 0, -scene.ground_height_m - c.z())});
    }
  }

  Hit cast(const Ray& ray) const {
    Hit best;
    auto offer = [&](double t, ScanSurface s, uint8_t refl) {
      if (t < best.range_m) best = {t, s, refl};
    };
    const double t_ground =
        hit_plane(ray, Vector3d(0, 0, -scene_.ground_height_m), Vector3d::UnitZ());
    if (ray.origin.x() + t_ground * ray.dir.x() <= scene_.ground_max_x_m)
      offer(t_ground, ScanSurface::kGround, scene_.ground_reflectivity);
    for (const ScanPlane& wall : scene_.walls) {
      const double t = hit_plane(ray, vec(wall.point_m), vec(wall.normal));
      if (t < best.range_m && wall.solid_at) {
        const Vector3d p = ray.origin + t * ray.dir;
        if (!wall.solid_at({p.x(), p.y(), p.z()})) continue;
      }
      offer(t, ScanSurface::kWall, wall.reflectivity);
    }
    for (const ScanPanel& panel : scene_.panels)
      offer(hit_panel(ray, panel), ScanSurface::kScenery, panel.reflectivity);
    for (const ScanBlock& block : scene_.blocks)
      offer(hit_slabs(ray.origin, ray.dir, vec(block.min_m), vec(block.max_m)),
            ScanSurface::kScenery, block.reflectivity);
    if (scene_.anchor) {
      const ScanAnchor& a = *scene_.anchor;
      offer(a.shape == AnchorShape::kBox ? hit_box(ray, a) : hit_cone(ray, a), ScanSurface::kAnchor,
            a.reflectivity);
      for (const auto& leg : legs_) {
        offer(hit_leg(ray, leg.first, leg.second, a.leg_radius_m), ScanSurface::kTripod,
              a.tripod_reflectivity);
      }
    }
    return best;
  }

 private:
  const ScanScene& scene_;
  std::vector<std::pair<Vector3d, Vector3d>> legs_;
};

}  // namespace

Vec3 rosette_direction(double t_s, const LivoxScanOptions& o, double phase_a_rad,
                       double phase_b_rad) {
  // Each prism deflects the beam by a quarter of the field angle; aligned they
  // reach the edge of the cone, opposed they cancel on the axis.
  const double deflection_rad = 0.25 * o.fov_deg * kRadPerDeg;
  const double a = 2 * kPi * o.prism_a_hz * t_s + phase_a_rad;
  const double b = -2 * kPi * o.prism_b_hz * t_s + phase_b_rad;
  const double u = deflection_rad * (std::cos(a) + std::cos(b));  // towards +y (left)
  const double v = deflection_rad * (std::sin(a) + std::sin(b));  // towards +z (up)
  const double off_axis = std::hypot(u, v);
  if (off_axis < 1e-15) return {1.0, 0.0, 0.0};
  const double s = std::sin(off_axis) / off_axis;
  return {std::cos(off_axis), u * s, v * s};
}

LivoxScan simulate_livox_scan(const ScanScene& scene, const LidarPose& pose,
                              const LivoxScanOptions& o, Rng& rng) {
  if (!(o.duration_s > 0) || !(o.point_rate_hz > 0) || o.frame_duration_ms == 0) {
    throw_input_error("livox scan", "duration, point rate and frame duration must be positive");
  }
  if (!(o.fov_deg > 0 && o.fov_deg < 180)) {
    throw_input_error("livox scan", "field of view must lie between 0 and 180 degrees", "fov_deg");
  }
  LivoxScan scan;
  std::uniform_real_distribution<double> phase(0.0, 2 * kPi);
  scan.prism_a_phase_rad = phase(rng);
  scan.prism_b_phase_rad = phase(rng);
  std::normal_distribution<double> unit_normal(0.0, 1.0);

  const Eigen::Matrix3d to_scene = rotation(pose.roll_deg, pose.pitch_deg, pose.yaw_deg);
  const Vector3d origin = vec(pose.position_m);
  const SceneCaster caster(scene);

  const size_t packages = static_cast<size_t>(o.duration_s * o.point_rate_hz) / kPointsPerPackage;
  const double frame_s = o.frame_duration_ms * 1e-3;
  scan.surfaces.reserve(packages * kPointsPerPackage);
  for (size_t k = 0; k < packages; ++k) {
    const size_t first_point = k * kPointsPerPackage;
    const double package_t_s = first_point / o.point_rate_hz;
    const int64_t frame_index = static_cast<int64_t>(std::floor(package_t_s / frame_s + 1e-9));
    if (scan.frames.empty() || scan.frames.back().frame_index != frame_index) {
      io::LidarFrame frame;
      frame.frame_index = frame_index;
      frame.timestamp_ns = o.start_time_ns + static_cast<uint64_t>(std::llround(package_t_s * 1e9));
      frame.points.reserve(static_cast<size_t>(frame_s * o.point_rate_hz) + kPointsPerPackage);
      scan.frames.push_back(std::move(frame));
    }
    std::vector<io::LidarPoint>& out = scan.frames.back().points;
    for (size_t i = 0; i < kPointsPerPackage; ++i) {
      const double t_s = (first_point + i) / o.point_rate_hz;
      const Vec3 d = rosette_direction(t_s, o, scan.prism_a_phase_rad, scan.prism_b_phase_rad);
      const Vector3d d_sensor(d[0], d[1], d[2]);
      const Hit hit = caster.cast({origin, to_scene * d_sensor});
      // Draw noise for every beam so the random stream does not depend on the scene.
      const double range_noise = o.range_noise_m * unit_normal(rng);
      const double refl_noise = o.reflectivity_noise * unit_normal(rng);
      if (hit.surface == ScanSurface::kNone || hit.range_m > o.max_range_m ||
          hit.range_m < o.min_range_m) {
        out.push_back(io::LidarPoint{});
        scan.surfaces.push_back(ScanSurface::kNone);
        continue;
      }
      const double range = std::max(hit.range_m + range_noise, o.min_range_m);
      const double refl = std::clamp(std::round(hit.reflectivity + refl_noise), 0.0, 255.0);
      out.push_back({static_cast<float>(d_sensor.x() * range),
                     static_cast<float>(d_sensor.y() * range),
                     static_cast<float>(d_sensor.z() * range), static_cast<uint8_t>(refl)});
      scan.surfaces.push_back(hit.surface);
    }
  }
  return scan;
}

io::LidarDeviceInfo mid70_device_info(const std::string& serial) {
  io::LidarDeviceInfo info;
  info.lidar_sn = serial;
  info.device_type = static_cast<uint8_t>(io::LivoxDeviceType::kMid70);
  return info;
}

SensorDirection sensor_direction(const LidarPose& pose, const Vec3& p_scene_m) {
  const Vector3d p = rotation(pose.roll_deg, pose.pitch_deg, pose.yaw_deg).transpose() *
                     (vec(p_scene_m) - vec(pose.position_m));
  return {std::atan2(p.y(), p.x()) / kRadPerDeg,
          std::atan2(p.z(), std::hypot(p.x(), p.y())) / kRadPerDeg};
}

io::LidarExtrinsic to_extrinsic(const LidarPose& pose) {
  io::LidarExtrinsic e;
  e.enabled = true;
  e.roll_deg = static_cast<float>(pose.roll_deg);
  e.pitch_deg = static_cast<float>(pose.pitch_deg);
  e.yaw_deg = static_cast<float>(pose.yaw_deg);
  e.x_m = static_cast<float>(pose.position_m[0]);
  e.y_m = static_cast<float>(pose.position_m[1]);
  e.z_m = static_cast<float>(pose.position_m[2]);
  return e;
}

Vec3 scene_from_world(const Vec3& p) {
  return {p[2], -p[0], -p[1]};
}

LidarToWorld lidar_to_world(const LidarPose& pose) {
  // world_from_scene undoes scene_from_world: x_w = -y_s, y_w = -z_s, z_w = x_s.
  Eigen::Matrix3d world_from_scene;
  world_from_scene << 0, -1, 0, 0, 0, -1, 1, 0, 0;
  const Eigen::Matrix3d r =
      world_from_scene * rotation(pose.roll_deg, pose.pitch_deg, pose.yaw_deg);
  const Vector3d t = world_from_scene * vec(pose.position_m);
  LidarToWorld out;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) out.rotation[i][j] = r(i, j);
    out.translation_m[i] = t[i];
  }
  return out;
}

}  // namespace fbd::sim
