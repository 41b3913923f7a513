#pragma once
// Hand-built point clouds that owe nothing to the simulator's rosette: points
// spread evenly over surface area with a density that falls with the square
// of the range, range noise along the beam. Everything in the LiDAR frame.
#include <Eigen/Geometry>
#include <cmath>
#include <random>
#include <vector>

#include "fbd/io/point_cloud.h"
#include "fbd/io/rig.h"

namespace fbd::lidar::testing {

using Eigen::Vector3d;

class CloudBuilder {
 public:
  // points_per_sr: returns per steradian of solid angle the surface subtends.
  CloudBuilder(double points_per_sr, double range_noise_m, uint64_t seed)
      : points_per_sr_(points_per_sr), noise_(0.0, range_noise_m), rng_(seed) {}

  // A parallelogram corner + s a + t b, s, t in [0, 1], if it faces the sensor.
  void add_patch(const Vector3d& corner, const Vector3d& a, const Vector3d& b,
                 uint8_t reflectivity) {
    const Vector3d normal = a.cross(b);
    const double area = normal.norm();
    const Vector3d centre = corner + 0.5 * (a + b);
    const Vector3d to_sensor = -centre;
    const double facing = normal.dot(to_sensor) / (area * to_sensor.norm());
    if (std::abs(facing) < 1e-6) return;
    const double solid_angle = area * std::abs(facing) / to_sensor.squaredNorm();
    const int n = static_cast<int>(std::round(points_per_sr_ * solid_angle));
    std::uniform_real_distribution<double> u(0.0, 1.0);
    for (int i = 0; i < n; ++i) add_point(corner + u(rng_) * a + u(rng_) * b, reflectivity);
  }

  // Axis-aligned in its own frame, turned by yaw_deg about `up`, only the
  // faces that look towards the sensor (a convex box hides the others).
  void add_box(const Vector3d& centre, const Vector3d& size, double yaw_deg, const Vector3d& up,
               uint8_t reflectivity) {
    const Vector3d z = up.normalized();
    const Vector3d x0 = z.unitOrthogonal();
    const Eigen::AngleAxisd turn(yaw_deg * M_PI / 180.0, z);
    const Vector3d x = turn * x0, y = z.cross(x);
    const Vector3d axes[3] = {x * size.x(), y * size.y(), z * size.z()};
    for (int k = 0; k < 3; ++k) {
      const Vector3d& n = axes[k];
      const Vector3d& a = axes[(k + 1) % 3];
      const Vector3d& b = axes[(k + 2) % 3];
      for (double side : {-0.5, 0.5}) {
        const Vector3d face_centre = centre + side * n;
        if ((side * n).dot(-face_centre) <= 0) continue;  // faces away
        add_patch(face_centre - 0.5 * a - 0.5 * b, a, b, reflectivity);
      }
    }
  }

  void add_point(const Vector3d& p, uint8_t reflectivity) {
    const double r = p.norm();
    const Vector3d q = p * ((r + noise_(rng_)) / r);
    cloud_.points.push_back({static_cast<float>(q.x()), static_cast<float>(q.y()),
                             static_cast<float>(q.z()), reflectivity});
  }

  io::PointCloud& cloud() { return cloud_; }

 private:
  double points_per_sr_;
  std::normal_distribution<double> noise_;
  std::mt19937_64 rng_;
  io::PointCloud cloud_;
};

// A rig whose LiDAR sits at `lidar_in_camera_m` with Livox axes renamed to
// camera axes and then turned by `pitch_deg` (nose down positive) about the LiDAR's y axis.
inline io::Rig rig_with_lidar(const Vector3d& lidar_in_camera_m, double pitch_deg = 0.0) {
  io::Rig rig;
  Eigen::Matrix3d camera_from_livox;
  camera_from_livox << 0, -1, 0, 0, 0, -1, 1, 0, 0;
  const Eigen::Matrix3d r =
      camera_from_livox *
      Eigen::AngleAxisd(pitch_deg * M_PI / 180.0, Vector3d::UnitY()).toRotationMatrix();
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) rig.lidar_to_camera_rotation[i][j] = r(i, j);
    rig.lidar_to_camera_translation_m[i] = lidar_in_camera_m[i];
  }
  return rig;
}

}  // namespace fbd::lidar::testing
