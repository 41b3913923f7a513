#include "fbd/lidar/depth_map.h"

#include <cmath>

#include "fbd/core/error.h"

namespace fbd::lidar {

SparseDepthMap project_depth_map(const io::PointCloud& cloud, const io::Rig& rig,
                                 const io::CameraIntrinsics& camera,
                                 const DepthMapOptions& options) {
  if (camera.width <= 0 || camera.height <= 0 || !(camera.fx_px > 0) || !(camera.fy_px > 0)) {
    throw_input_error("camera " + camera.name, "needs a positive size and focal length");
  }
  const auto& r = rig.lidar_to_camera_rotation;
  const auto& t = rig.lidar_to_camera_translation_m;
  SparseDepthMap out;
  out.depth_m = cv::Mat::zeros(camera.height, camera.width, CV_32FC1);
  for (const io::LidarPoint& p : cloud.points) {
    const double xl = p.x_m, yl = p.y_m, zl = p.z_m;
    const double x = r[0][0] * xl + r[0][1] * yl + r[0][2] * zl + t[0];
    const double y = r[1][0] * xl + r[1][1] * yl + r[1][2] * zl + t[1];
    const double z = r[2][0] * xl + r[2][1] * yl + r[2][2] * zl + t[2];
    if (!(z >= options.min_depth_m && z <= options.max_depth_m)) continue;
    const double col = std::floor(camera.fx_px * x / z + camera.cx_px + 0.5);
    const double row = std::floor(camera.fy_px * y / z + camera.cy_px + 0.5);
    if (col < 0 || row < 0 || col >= camera.width || row >= camera.height) continue;
    ++out.projected_points;
    float& cell = out.depth_m.at<float>(static_cast<int>(row), static_cast<int>(col));
    const float depth = static_cast<float>(z);
    if (cell == 0.0f) {
      ++out.filled_pixels;
      cell = depth;
    } else if (depth < cell) {
      cell = depth;
    }
  }
  return out;
}

}  // namespace fbd::lidar
