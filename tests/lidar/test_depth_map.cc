// Sparse depth maps: a known point lands on the right pixel with the right
// depth, the nearest point wins a pixel, points behind the camera or outside
// the image are left out, and a simulated ground scan gives ground depths.
#include <gtest/gtest.h>

#include <cmath>

#include "cloud_fixtures.h"
#include "fbd/core/error.h"
#include "fbd/lidar/depth_map.h"
#include "fbd/sim/livox_scan.h"

namespace fbd::lidar {
namespace {

using Eigen::Vector3d;

io::CameraIntrinsics small_camera() {
  io::CameraIntrinsics c;
  c.name = "100x80";
  c.width = 100;
  c.height = 80;
  c.fx_px = 50;
  c.fy_px = 60;
  c.cx_px = 49.5;
  c.cy_px = 39.5;
  return c;
}

// The LiDAR-frame point that the rig puts at p_camera.
io::LidarPoint lidar_point(const io::Rig& rig, const Vector3d& p_camera) {
  Eigen::Matrix3d r;
  Vector3d t;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) r(i, j) = rig.lidar_to_camera_rotation[i][j];
    t[i] = rig.lidar_to_camera_translation_m[i];
  }
  const Vector3d p = r.transpose() * (p_camera - t);
  return {static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z()), 50};
}

TEST(LidarDepthMap, KnownPointsLandOnTheirPixelsNearestWins) {
  const io::Rig rig = testing::rig_with_lidar(Vector3d(0.03, -0.1, 0.05), 4.0);
  const io::CameraIntrinsics cam = small_camera();
  io::PointCloud cloud;
  // u = 50 * 0.41 / 4 + 49.5 = 54.625 → column 55; v = 60 * -0.18 / 4 + 39.5 = 36.8 → row 37
  const Vector3d near_point(0.41, -0.18, 4.0);
  cloud.points.push_back(lidar_point(rig, 2.5 * near_point));  // same ray, farther: hidden
  cloud.points.push_back(lidar_point(rig, near_point));
  cloud.points.push_back(lidar_point(rig, 1.5 * near_point));  // after the near one: still hidden
  cloud.points.push_back(lidar_point(rig, Vector3d(-0.98, 0.52, 2.0)));  // u 25.0, v 55.1
  cloud.points.push_back(lidar_point(rig, Vector3d(0.0, 0.0, -3.0)));    // behind the camera
  cloud.points.push_back(lidar_point(rig, Vector3d(5.0, 0.0, 2.0)));     // right of the image
  const SparseDepthMap map = project_depth_map(cloud, rig, cam);
  ASSERT_EQ(map.depth_m.type(), CV_32FC1);
  ASSERT_EQ(map.depth_m.rows, 80);
  ASSERT_EQ(map.depth_m.cols, 100);
  EXPECT_EQ(map.projected_points, 4u);
  EXPECT_EQ(map.filled_pixels, 2u);
  EXPECT_NEAR(map.depth_m.at<float>(37, 55), 4.0f, 1e-4);
  EXPECT_NEAR(map.depth_m.at<float>(55, 25), 2.0f, 1e-4);
  EXPECT_EQ(cv::countNonZero(map.depth_m), 2);
}

TEST(LidarDepthMap, SimulatedGroundDepthsFollowTheCameraHeight) {
  sim::ScanScene scene;
  scene.ground_height_m = 1.2;
  sim::LidarPose pose;
  pose.position_m = {0.0, 0.0, -0.1};
  pose.pitch_deg = 10.0;  // nose down to see plenty of ground
  const sim::LidarToWorld x = sim::lidar_to_world(pose);
  io::Rig rig;
  rig.lidar_to_camera_rotation = x.rotation;
  rig.lidar_to_camera_translation_m = x.translation_m;
  sim::Rng rng = sim::make_rng(4, 0, sim::RngStream::kLidar);
  sim::LivoxScanOptions o;
  o.duration_s = 0.5;
  o.range_noise_m = 0.0;
  const sim::LivoxScan scan = sim::simulate_livox_scan(scene, pose, o, rng);
  io::LidarRecording rec;
  rec.frames = scan.frames;
  const io::CameraIntrinsics cam = io::default_intrinsics(320, 180, 67.0);
  const SparseDepthMap map = project_depth_map(io::merge_frames(rec), rig, cam);
  ASSERT_GT(map.filled_pixels, 1000u);
  // Ground plane y = 1.2 in the camera frame: a pixel row r sees it at
  // depth z = 1.2 fy / (r − cy), up to the half-pixel rounding of the row.
  int checked = 0;
  for (int row = 0; row < map.depth_m.rows; ++row) {
    for (int col = 0; col < map.depth_m.cols; ++col) {
      const float z = map.depth_m.at<float>(row, col);
      if (z == 0.0f) continue;
      ASSERT_GT(row - cam.cy_px, 0.0) << "ground above the horizon";
      const double z_lo = 1.2 * cam.fy_px / (row + 0.5 - cam.cy_px);
      const double z_hi =
          row - 0.5 - cam.cy_px > 0 ? 1.2 * cam.fy_px / (row - 0.5 - cam.cy_px) : 1e9;
      EXPECT_GE(z, z_lo - 1e-3);
      EXPECT_LE(z, z_hi + 1e-3);
      ++checked;
    }
  }
  EXPECT_GT(checked, 1000);
}

TEST(LidarDepthMap, CameraWithoutFocalLengthIsAnInputError) {
  io::CameraIntrinsics cam = small_camera();
  cam.fx_px = 0;
  EXPECT_THROW(project_depth_map(io::PointCloud{}, io::Rig{}, cam), Error);
}

}  // namespace
}  // namespace fbd::lidar
