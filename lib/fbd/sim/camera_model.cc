#include "fbd/sim/camera_model.h"

#include <Eigen/Geometry>
#include <cmath>

#include "fbd/core/error.h"

namespace fbd::sim {
namespace {
constexpr double kDegToRad = 3.14159265358979323846 / 180.0;
}

CameraModel::CameraModel(const CameraOptions& o) : options_(o) {
  if (o.width_px <= 0 || o.height_px <= 0)
    throw_input_error("camera", "width and height must be positive", "width_px");
  if (!(o.hfov_deg > 1.0 && o.hfov_deg < 170.0))
    throw_input_error("camera", "horizontal FOV must be in (1, 170) degrees", "hfov_deg");
  if (!(o.zoom >= 1.0)) throw_input_error("camera", "zoom must be >= 1", "zoom");
  if (!(o.readout_s >= 0.0)) throw_input_error("camera", "readout must be >= 0", "readout_s");
  focal_px_ = o.zoom * 0.5 * o.width_px / std::tan(0.5 * o.hfov_deg * kDegToRad);
  cx_px_ = 0.5 * (o.width_px - 1);
  cy_px_ = 0.5 * (o.height_px - 1);
  // Turning about x by +pitch carries the optical axis (0,0,1) toward +y (down).
  world_from_camera_ =
      Eigen::AngleAxisd(-o.pitch_deg * kDegToRad, Eigen::Vector3d::UnitX()).toRotationMatrix();
}

Eigen::Vector3d CameraModel::world_to_camera(const Eigen::Vector3d& p) const {
  return world_from_camera_.transpose() * p;
}

Eigen::Vector3d CameraModel::camera_to_world(const Eigen::Vector3d& p) const {
  return world_from_camera_ * p;
}

bool CameraModel::project(const Eigen::Vector3d& p_world, Eigen::Vector2d* pixel) const {
  const Eigen::Vector3d c = world_to_camera(p_world);
  if (c.z() <= 1e-6) return false;
  *pixel = {focal_px_ * c.x() / c.z() + cx_px_, focal_px_ * c.y() / c.z() + cy_px_};
  return true;
}

Eigen::Vector3d CameraModel::pixel_ray_world(double u, double v) const {
  return camera_to_world(Eigen::Vector3d((u - cx_px_) / focal_px_, (v - cy_px_) / focal_px_, 1.0));
}

Eigen::Matrix2d CameraModel::local_jacobian(const Eigen::Vector3d& p_world) const {
  const Eigen::Vector3d c = world_to_camera(p_world);
  const double iz = 1.0 / c.z();
  Eigen::Matrix<double, 2, 3> dpi;
  dpi << focal_px_ * iz, 0.0, -focal_px_ * c.x() * iz * iz,  //
      0.0, focal_px_ * iz, -focal_px_ * c.y() * iz * iz;
  const Eigen::Matrix<double, 3, 2> axes = world_from_camera_.transpose().leftCols<2>();
  return dpi * axes;
}

double aim_pitch_deg(const CameraOptions& o, double height_m, double depth_m, double row_fraction) {
  CameraOptions level = o;
  level.pitch_deg = 0.0;
  const CameraModel cam(level);
  const double row = row_fraction * (o.height_px - 1);
  // Angle of the target below the horizon minus the angle of the row below the axis.
  const double target = std::atan2(height_m, depth_m);
  const double row_angle = std::atan2(row - cam.cy_px(), cam.focal_px());
  return (target - row_angle) / kDegToRad;
}

}  // namespace fbd::sim
