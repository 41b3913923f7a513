#pragma once
// Pinhole phone camera with an optional clip-on telescope (a focal length
// multiplier), a downward pitch and a rolling-shutter readout.
//
// The world frame is the one of trajectory.h (x right, y down, z forward,
// camera at the origin). The camera frame equals the world frame turned about
// x by the pitch: a positive pitch looks down toward the floor. Pixel (u, v)
// has its centre at integer coordinates; the optical axis meets the image at
// ((width - 1) / 2, (height - 1) / 2).
#include <Eigen/Core>

namespace fbd::sim {

struct CameraOptions {
  int width_px = 640;
  int height_px = 360;
  double hfov_deg = 67.0;    // phone main camera, horizontal
  double zoom = 1.0;         // telescope magnification: multiplies the focal length
  double pitch_deg = 0.0;    // downward tilt
  double readout_s = 0.003;  // top-to-bottom rolling-shutter readout; 0 = global shutter
};

class CameraModel {
 public:
  // Throws fbd::Error (input) for a non-positive size, FOV outside (1, 170) deg,
  // zoom < 1 or a readout that is negative.
  explicit CameraModel(const CameraOptions& options = {});

  const CameraOptions& options() const { return options_; }
  int width_px() const { return options_.width_px; }
  int height_px() const { return options_.height_px; }
  double focal_px() const { return focal_px_; }
  double cx_px() const { return cx_px_; }
  double cy_px() const { return cy_px_; }

  Eigen::Vector3d world_to_camera(const Eigen::Vector3d& p_world) const;
  Eigen::Vector3d camera_to_world(const Eigen::Vector3d& p_camera) const;
  // Pixel of a world point; false when the point is not in front of the camera.
  bool project(const Eigen::Vector3d& p_world, Eigen::Vector2d* pixel) const;
  // Unit-free world direction of the ray through a pixel.
  Eigen::Vector3d pixel_ray_world(double u, double v) const;
  // 2x2 derivative of the pixel with respect to a world (x, y) offset at a
  // point: the local image of a small body facing the camera.
  Eigen::Matrix2d local_jacobian(const Eigen::Vector3d& p_world) const;

  // Delay of row `row` behind row 0 (readout_s × row / height).
  double row_time_offset_s(double row) const {
    return options_.readout_s * row / options_.height_px;
  }

 private:
  CameraOptions options_;
  double focal_px_ = 0.0;
  double cx_px_ = 0.0;
  double cy_px_ = 0.0;
  Eigen::Matrix3d world_from_camera_ = Eigen::Matrix3d::Identity();
};

// Downward pitch (degrees) that puts a floor point at depth `depth_m`, with the
// camera `height_m` above the floor, on image row `row_fraction` × height.
double aim_pitch_deg(const CameraOptions& options, double height_m, double depth_m,
                     double row_fraction);

}  // namespace fbd::sim
