// The simulated Mid-70 scan: rate, field of view, coverage, geometry of the
// anchor and ground returns, determinism, and the LVX round trip.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <set>
#include <vector>

#include "../support/temp_dir.h"
#include "fbd/core/error.h"
#include "fbd/io/lvx.h"
#include "fbd/sim/livox_scan.h"

namespace fbd::sim {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kHalfFovRad = 0.5 * 70.4 * kPi / 180.0;

double off_axis_rad(const io::LidarPoint& p) {
  const double r = std::sqrt(double(p.x_m) * p.x_m + double(p.y_m) * p.y_m + double(p.z_m) * p.z_m);
  return std::acos(std::clamp(p.x_m / r, -1.0, 1.0));
}

std::vector<io::LidarPoint> all_points(const LivoxScan& scan) {
  std::vector<io::LidarPoint> out;
  for (const auto& f : scan.frames) out.insert(out.end(), f.points.begin(), f.points.end());
  return out;
}

struct Stats {
  double mean = 0, sd = 0;
  size_t n = 0;
};
Stats stats(const std::vector<double>& v) {
  Stats s;
  s.n = v.size();
  if (v.empty()) return s;
  s.mean = std::accumulate(v.begin(), v.end(), 0.0) / v.size();
  double ss = 0;
  for (double x : v) ss += (x - s.mean) * (x - s.mean);
  s.sd = std::sqrt(ss / std::max<size_t>(1, v.size() - 1));
  return s;
}

ScanScene anchor_scene() {
  ScanScene scene;
  scene.ground_height_m = 1.5;
  ScanAnchor anchor;
  anchor.center_m = {8.0, 0.0, 0.0};  // at sensor height: only its front face is visible
  anchor.size_m = {0.4, 0.4, 0.4};
  scene.anchor = anchor;
  return scene;
}

TEST(LivoxScan, PointRateFramesAndTimestamps) {
  Rng rng = make_rng(1, 0, RngStream::kLidar);
  LivoxScanOptions options;
  options.duration_s = 2.0;
  const LivoxScan scan = simulate_livox_scan(anchor_scene(), LidarPose{}, options, rng);
  const size_t points = all_points(scan).size();
  EXPECT_NEAR(double(points), 200000.0, 96.0);
  EXPECT_EQ(scan.surfaces.size(), points);
  ASSERT_EQ(scan.frames.size(), 40u);  // 2 s of 50 ms frames
  for (size_t f = 0; f < scan.frames.size(); ++f) {
    const auto& frame = scan.frames[f];
    EXPECT_EQ(frame.frame_index, static_cast<int64_t>(f));
    EXPECT_EQ(frame.points.size() % 96, 0u);
    // About 5000 points a frame (the last one may lose the scan's partial package),
    // starting within one package of the frame boundary.
    EXPECT_NEAR(double(frame.points.size()), 5000.0, f + 1 < scan.frames.size() ? 96.0 : 192.0);
    EXPECT_GE(frame.timestamp_ns, f * 50'000'000ull);
    EXPECT_LT(frame.timestamp_ns, f * 50'000'000ull + 960'000ull);
  }
}

TEST(LivoxScan, ReturnsStayInsideTheConeAndFillIt) {
  ScanScene scene;
  scene.ground_height_m = 1000.0;  // out of the way: only the wall is seen
  scene.walls.push_back({{20.0, 0.0, 0.0}, {-1.0, 0.0, 0.0}, 80, {}});
  Rng rng = make_rng(2, 0, RngStream::kLidar);
  LivoxScanOptions options;
  options.duration_s = 1.0;
  const LivoxScan scan = simulate_livox_scan(scene, LidarPose{}, options, rng);

  // Occupied 0.5° cells of the field, after one frame and after the full second.
  auto cell = [](const io::LidarPoint& p) {
    const double y_deg = std::atan2(p.y_m, p.x_m) * 180 / kPi;
    const double z_deg = std::atan2(p.z_m, p.x_m) * 180 / kPi;
    return std::make_pair(int(std::floor(y_deg * 2)), int(std::floor(z_deg * 2)));
  };
  std::set<std::pair<int, int>> first_frame, whole;
  size_t returns = 0;
  double max_off_axis = 0;
  int outer_ring = 0;
  for (size_t f = 0; f < scan.frames.size(); ++f) {
    for (const auto& p : scan.frames[f].points) {
      ASSERT_FALSE(io::is_no_return(p));  // the wall covers the whole field
      ++returns;
      const double a = off_axis_rad(p);
      max_off_axis = std::max(max_off_axis, a);
      outer_ring += a > 0.9 * kHalfFovRad;
      whole.insert(cell(p));
      if (f == 0) first_frame.insert(cell(p));
    }
  }
  EXPECT_LE(max_off_axis, kHalfFovRad + 1e-6);
  EXPECT_GT(max_off_axis, 0.99 * kHalfFovRad);
  EXPECT_GT(outer_ring, 1000);
  // Non-repetitive: later frames land in new cells instead of retracing the first.
  EXPECT_GT(whole.size(), 4 * first_frame.size());
  // and after a second nearly every cell of the 70.4° disk (2·35.2 cells across) is hit.
  EXPECT_GT(double(whole.size()), 0.85 * kPi * 70.4 * 70.4);
  EXPECT_EQ(returns, scan.surfaces.size());
}

TEST(LivoxScan, AnchorPointsLieOnItsFaceWithinRangeNoise) {
  Rng rng = make_rng(3, 0, RngStream::kLidar);
  LivoxScanOptions options;
  options.duration_s = 2.0;
  const LivoxScan scan = simulate_livox_scan(anchor_scene(), LidarPose{}, options, rng);
  // Chosen by geometry, not by label: beams through the front face's middle.
  std::vector<double> residual_m;
  std::vector<double> reflectivity;
  const std::vector<io::LidarPoint> points = all_points(scan);
  for (size_t i = 0; i < points.size(); ++i) {
    const auto& p = points[i];
    if (io::is_no_return(p)) continue;
    const double r =
        std::sqrt(double(p.x_m) * p.x_m + double(p.y_m) * p.y_m + double(p.z_m) * p.z_m);
    const double dy = p.y_m / r, dz = p.z_m / r, dx = p.x_m / r;
    // Where this beam crosses the face plane x = 7.8.
    const double t_face = 7.8 / dx;
    if (std::abs(dy * t_face) > 0.18 || std::abs(dz * t_face) > 0.18) continue;
    EXPECT_EQ(scan.surfaces[i], ScanSurface::kAnchor);
    residual_m.push_back(r - t_face);
    reflectivity.push_back(p.reflectivity);
  }
  const Stats s = stats(residual_m);
  ASSERT_GT(s.n, 100u);
  EXPECT_NEAR(s.mean, 0.0, 0.004);
  EXPECT_GT(s.sd, 0.015);
  EXPECT_LT(s.sd, 0.025);
  const Stats refl = stats(reflectivity);
  EXPECT_NEAR(refl.mean, 160.0, 1.0);
  EXPECT_GT(refl.sd, 1.0);  // varies point to point
  EXPECT_LT(refl.sd, 6.0);

  // The tripod is seen too, between the anchor and the ground.
  const size_t tripod =
      std::count(scan.surfaces.begin(), scan.surfaces.end(), ScanSurface::kTripod);
  EXPECT_GT(tripod, 10u);
}

TEST(LivoxScan, ConeAnchorIsHitAtItsSurface) {
  ScanScene scene = anchor_scene();
  scene.anchor->shape = AnchorShape::kCone;
  scene.anchor->size_m = {0.6, 0.6, 0.6};
  Rng rng = make_rng(4, 0, RngStream::kLidar);
  LivoxScanOptions options;
  options.duration_s = 1.0;
  options.range_noise_m = 0.0;
  const LivoxScan scan = simulate_livox_scan(scene, LidarPose{}, options, rng);
  const auto points = all_points(scan);
  size_t n = 0;
  for (size_t i = 0; i < points.size(); ++i) {
    if (scan.surfaces[i] != ScanSurface::kAnchor) continue;
    ++n;
    // On the mantle: radius from the axis shrinks linearly from 0.3 at the base to 0 at the apex.
    const double radial = std::hypot(points[i].x_m - 8.0, points[i].y_m);
    const double expected = 0.3 * (0.3 - points[i].z_m) / 0.6;
    EXPECT_NEAR(radial, expected, 2e-3) << "point " << i;
  }
  EXPECT_GT(n, 100u);
}

TEST(LivoxScan, GroundPointsAtGroundHeightAndPoseAsExtrinsicReadsBackInSceneFrame) {
  ScanScene scene;
  scene.ground_height_m = 1.2;
  LidarPose pose;
  pose.position_m = {0.1, -0.05, 0.2};
  pose.pitch_deg = 15.0;  // tilted down towards the ground
  pose.yaw_deg = 10.0;
  Rng rng = make_rng(5, 0, RngStream::kLidar);
  LivoxScanOptions options;
  options.duration_s = 0.5;
  const LivoxScan scan = simulate_livox_scan(scene, pose, options, rng);

  const fbd::testing::TempDir tmp;
  io::LidarDeviceInfo device = mid70_device_info();
  device.extrinsic = to_extrinsic(pose);
  io::write_lvx(tmp / "scan.lvx", device, scan.frames);
  const io::PointCloud cloud = io::read_point_cloud(tmp / "scan.lvx");
  std::vector<double> z;
  for (const auto& p : cloud.points) z.push_back(p.z_m);
  const Stats s = stats(z);
  ASSERT_GT(s.n, 10000u);
  EXPECT_NEAR(s.mean, -1.2, 0.003);
  EXPECT_LT(s.sd, 0.02);
  for (double v : z) ASSERT_NEAR(v, -1.2, 0.12);

  // Without extrinsics the same points sit in the tilted sensor frame instead.
  const std::vector<io::LidarPoint> raw = all_points(scan);
  const size_t ground =
      std::count(scan.surfaces.begin(), scan.surfaces.end(), ScanSurface::kGround);
  EXPECT_EQ(ground, cloud.points.size());
  double raw_mean_z = 0;
  for (const auto& p : raw) raw_mean_z += io::is_no_return(p) ? 0.0 : p.z_m;
  EXPECT_GT(std::abs(raw_mean_z / ground + 1.2), 0.1);
}

TEST(LivoxScan, WrittenLvxParsesBackWithTheSameCount) {
  Rng rng = make_rng(6, 0, RngStream::kLidar);
  LivoxScanOptions options;
  options.duration_s = 1.0;
  ScanScene scene = anchor_scene();
  const LivoxScan scan = simulate_livox_scan(scene, LidarPose{}, options, rng);
  const fbd::testing::TempDir tmp;
  io::write_lvx(tmp / "anchor.lvx", mid70_device_info(), scan.frames);
  const io::LidarRecording rec = io::read_lvx(tmp / "anchor.lvx");
  ASSERT_EQ(rec.frames.size(), scan.frames.size());
  EXPECT_EQ(rec.devices.at(0).device_type, static_cast<uint8_t>(io::LivoxDeviceType::kMid70));
  size_t returns = 0, sky = 0;
  for (size_t f = 0; f < scan.frames.size(); ++f) {
    ASSERT_EQ(rec.frames[f].points.size(), scan.frames[f].points.size());
    EXPECT_EQ(rec.frames[f].timestamp_ns, scan.frames[f].timestamp_ns);
    for (const auto& p : scan.frames[f].points) (io::is_no_return(p) ? sky : returns)++;
  }
  EXPECT_GT(sky, 0u);  // upper half of the field sees only sky
  const io::PointCloud cloud = io::merge_frames(rec);
  EXPECT_EQ(cloud.points.size(), returns);
  EXPECT_EQ(cloud.dropped_no_return, sky);
}

TEST(LivoxScan, DeterministicForASeedAndDifferentAcrossSeeds) {
  LivoxScanOptions options;
  options.duration_s = 0.2;
  Rng a = make_rng(9, 3, RngStream::kLidar), b = make_rng(9, 3, RngStream::kLidar);
  Rng c = make_rng(10, 3, RngStream::kLidar);
  const auto pa = all_points(simulate_livox_scan(anchor_scene(), LidarPose{}, options, a));
  const auto pb = all_points(simulate_livox_scan(anchor_scene(), LidarPose{}, options, b));
  const auto pc = all_points(simulate_livox_scan(anchor_scene(), LidarPose{}, options, c));
  ASSERT_EQ(pa.size(), pb.size());
  size_t same_ab = 0, same_ac = 0;
  for (size_t i = 0; i < pa.size(); ++i) {
    same_ab += pa[i].x_m == pb[i].x_m && pa[i].y_m == pb[i].y_m && pa[i].z_m == pb[i].z_m;
    same_ac += !io::is_no_return(pa[i]) && pa[i].x_m == pc[i].x_m && pa[i].y_m == pc[i].y_m;
  }
  EXPECT_EQ(same_ab, pa.size());
  EXPECT_LT(same_ac, pa.size() / 100);
}

TEST(LivoxScan, WorldFrameHelpersAgreeWithTheRigConvention) {
  // A point 5 m ahead, 1 m right and 0.5 m below the camera in world axes.
  const Vec3 s = scene_from_world({1.0, 0.5, 5.0});
  EXPECT_DOUBLE_EQ(s[0], 5.0);
  EXPECT_DOUBLE_EQ(s[1], -1.0);
  EXPECT_DOUBLE_EQ(s[2], -0.5);
  // An unrotated sensor: the rig's default Livox→camera axis swap, applied to a
  // sensor point, lands where the world point is.
  LidarPose pose;
  pose.position_m = {0.0, 0.1, 0.2};  // 10 cm left of and 20 cm above the camera
  pose.yaw_deg = 30.0;
  const LidarToWorld m = lidar_to_world(pose);
  const double c = std::cos(30.0 * kPi / 180), si = std::sin(30.0 * kPi / 180);
  const double p_lidar[3] = {2.0, 0.0, 0.0};  // 2 m along the sensor's forward axis
  double p_world[3];
  for (int i = 0; i < 3; ++i) {
    p_world[i] = m.translation_m[i];
    for (int j = 0; j < 3; ++j) p_world[i] += m.rotation[i][j] * p_lidar[j];
  }
  // Yawed 30° to the left: forward 2 cos30, left 2 sin30 (world x is right).
  EXPECT_NEAR(p_world[2], 2 * c, 1e-12);
  EXPECT_NEAR(p_world[0], -2 * si - 0.1, 1e-12);
  EXPECT_NEAR(p_world[1], -0.2, 1e-12);
}

TEST(LivoxScan, BadOptionsAreInputErrors) {
  Rng rng = make_rng(1, 0, RngStream::kLidar);
  LivoxScanOptions options;
  options.duration_s = 0.0;
  EXPECT_THROW(simulate_livox_scan(anchor_scene(), LidarPose{}, options, rng), Error);
  options.duration_s = 1.0;
  options.fov_deg = 200.0;
  EXPECT_THROW(simulate_livox_scan(anchor_scene(), LidarPose{}, options, rng), Error);
}

}  // namespace
}  // namespace fbd::sim
