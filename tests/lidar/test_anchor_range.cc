// The anchor range: simulated Mid-70 scans of boxes and cones on tripods from
// 2 to 50 m, picking the anchor among clutter, the three selection modes,
// ambiguity, missing anchors, and hand-built clouds with a tilted ground.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "../support/temp_dir.h"
#include "cloud_fixtures.h"
#include "fbd/core/error.h"
#include "fbd/io/point_cloud.h"
#include "fbd/lidar/anchor_range.h"
#include "fbd/sim/livox_scan.h"

namespace fbd::lidar {
namespace {

using Eigen::Vector3d;
using testing::CloudBuilder;
using testing::rig_with_lidar;
constexpr double kGroundHeightM = 1.5;

// The LiDAR a little below and beside the camera, nosed down and turned a bit,
// as it sits on a real rig.
sim::LidarPose rig_pose() {
  sim::LidarPose pose;
  pose.position_m = {0.05, -0.08, -0.12};  // scene frame: forward, left, up
  pose.pitch_deg = 3.0;                    // Livox pitch about y: nose down
  pose.yaw_deg = 1.5;
  pose.roll_deg = 0.5;
  return pose;
}

io::Rig rig_for(const sim::LidarPose& pose) {
  const sim::LidarToWorld x = sim::lidar_to_world(pose);
  io::Rig rig;
  rig.lidar_to_camera_rotation = x.rotation;
  rig.lidar_to_camera_translation_m = x.translation_m;
  return rig;
}

io::PointCloud scan_cloud(const sim::ScanScene& scene, const sim::LidarPose& pose, uint64_t seed,
                          double duration_s = 2.0) {
  sim::Rng rng = sim::make_rng(seed, 0, sim::RngStream::kLidar);
  sim::LivoxScanOptions options;
  options.duration_s = duration_s;
  const sim::LivoxScan scan = sim::simulate_livox_scan(scene, pose, options, rng);
  io::LidarRecording recording;
  recording.frames = scan.frames;
  return io::merge_frames(recording);
}

sim::ScanAnchor anchor_at(double distance_m, double lateral_m, sim::AnchorShape shape,
                          double height_above_floor_m = 0.8) {
  sim::ScanAnchor a;
  a.shape = shape;
  a.size_m = shape == sim::AnchorShape::kBox ? sim::Vec3{0.4, 0.4, 0.4} : sim::Vec3{0.4, 0.4, 0.6};
  a.center_m = {distance_m, lateral_m, -kGroundHeightM + height_above_floor_m};
  a.on_tripod = true;
  return a;
}

double norm(const sim::Vec3& v) {
  return std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
}
double true_range(const sim::ScanAnchor& a) {
  return norm(a.center_m);
}
double true_foot_range(const sim::ScanAnchor& a) {
  return norm({a.center_m[0], a.center_m[1], -kGroundHeightM});
}

struct Case {
  double distance_m;
  sim::AnchorShape shape;
  double yaw_deg;
};

class SimulatedAnchor : public ::testing::TestWithParam<Case> {};

TEST_P(SimulatedAnchor, RangeAndFootRangeWithinFiveCentimetres) {
  const Case c = GetParam();
  sim::ScanScene scene;
  scene.ground_height_m = kGroundHeightM;
  sim::ScanAnchor anchor = anchor_at(c.distance_m, 0.1, c.shape);
  anchor.yaw_deg = c.yaw_deg;
  scene.anchor = anchor;
  const sim::LidarPose pose = rig_pose();
  const io::PointCloud cloud = scan_cloud(scene, pose, 11 + static_cast<uint64_t>(c.distance_m));
  const AnchorRange r = estimate_anchor_range(cloud, rig_for(pose));
  EXPECT_NEAR(r.ground_range_m, true_foot_range(anchor), 0.05);
  EXPECT_NEAR(r.range_m, true_range(anchor), 0.05);
  EXPECT_FALSE(r.ambiguous) << r.ambiguity_reason;
  EXPECT_GE(r.point_count, 5u);
  // The centroid sees only the front: it must sit nearer than the centre.
  const double centroid_range = std::sqrt(r.centroid_camera_m[0] * r.centroid_camera_m[0] +
                                          r.centroid_camera_m[1] * r.centroid_camera_m[1] +
                                          r.centroid_camera_m[2] * r.centroid_camera_m[2]);
  EXPECT_LT(centroid_range, r.range_m);
  // Ground in the camera frame: normal up (−y) and the camera 1.5 m above it.
  EXPECT_LT(r.ground_plane[1], -0.99);
  EXPECT_NEAR(r.ground_plane[3], kGroundHeightM, 0.03);
  EXPECT_GT(r.spread_m, 0.0);
  EXPECT_LT(r.spread_m, 0.5);
}

INSTANTIATE_TEST_SUITE_P(
    LidarAnchor, SimulatedAnchor,
    ::testing::Values(Case{2, sim::AnchorShape::kBox, 0}, Case{2, sim::AnchorShape::kCone, 0},
                      Case{10, sim::AnchorShape::kBox, 30}, Case{10, sim::AnchorShape::kCone, 0},
                      Case{30, sim::AnchorShape::kBox, 0}, Case{30, sim::AnchorShape::kCone, 0},
                      Case{50, sim::AnchorShape::kBox, 0}, Case{50, sim::AnchorShape::kCone, 0}),
    [](const ::testing::TestParamInfo<Case>& info) {
      return std::string(info.param.shape == sim::AnchorShape::kBox ? "Box" : "Cone") +
             std::to_string(static_cast<int>(info.param.distance_m)) + "m";
    });

// A simulated scene with a backdrop wall, plus a second, brighter box added
// by hand farther off the axis.
struct ClutterScene {
  io::PointCloud cloud;
  sim::ScanAnchor anchor;
  Vector3d second_centre_lidar;
  double second_foot_range_m = 0;
  io::Rig rig;
};

ClutterScene clutter_scene() {
  ClutterScene s;
  sim::ScanScene scene;
  scene.ground_height_m = kGroundHeightM;
  s.anchor = anchor_at(12.0, -0.3, sim::AnchorShape::kBox);
  scene.anchor = s.anchor;
  sim::ScanPlane wall;
  wall.point_m = {18.0, 0.0, 0.0};
  wall.normal = {-1.0, 0.0, 0.0};
  scene.walls.push_back(wall);
  sim::LidarPose pose;
  pose.position_m = {0.0, -0.1, -0.05};
  s.rig = rig_for(pose);
  s.cloud = scan_cloud(scene, pose, 5, 1.0);
  // Second box: 9 m ahead, 1.6 m to the left (about 10 deg off the axis), on the floor.
  CloudBuilder builder(2.0e5, 0.02, 77);
  const Vector3d centre_scene(9.0, 1.6, -kGroundHeightM + 0.25);
  s.second_centre_lidar = centre_scene - Vector3d(0.0, -0.1, -0.05);
  builder.add_box(s.second_centre_lidar, Vector3d(0.5, 0.5, 0.5), 20.0, Vector3d::UnitZ(), 240);
  s.second_foot_range_m = Vector3d(9.0, 1.6, -kGroundHeightM).norm();
  s.cloud.points.insert(s.cloud.points.end(), builder.cloud().points.begin(),
                        builder.cloud().points.end());
  return s;
}

TEST(LidarAnchor, DefaultPicksTheClusterNearestTheOpticalAxis) {
  const ClutterScene s = clutter_scene();
  const AnchorRange r = estimate_anchor_range(s.cloud, s.rig);
  EXPECT_EQ(r.selection, AnchorSelection::kNearestToOpticalAxis);
  EXPECT_NEAR(r.ground_range_m, true_foot_range(s.anchor), 0.05);
  EXPECT_EQ(r.cluster_count, 2u);  // the wall is too large to be an anchor
  EXPECT_FALSE(r.ambiguous) << r.ambiguity_reason;
}

TEST(LidarAnchor, HintPicksTheOtherBox) {
  const ClutterScene s = clutter_scene();
  AnchorRangeOptions o;
  o.selection = AnchorSelection::kHint;
  const Vector3d& c = s.second_centre_lidar;
  o.hint_azimuth_deg = std::atan2(c.y(), c.x()) * 180.0 / M_PI + 1.0;  // a rough hint
  o.hint_elevation_deg = std::atan2(c.z(), std::hypot(c.x(), c.y())) * 180.0 / M_PI - 1.0;
  const AnchorRange r = estimate_anchor_range(s.cloud, s.rig, o);
  EXPECT_EQ(r.selection, AnchorSelection::kHint);
  EXPECT_NEAR(r.ground_range_m, s.second_foot_range_m, 0.05);

  // A hint pointing at nothing fails rather than falling back.
  o.hint_azimuth_deg = -25.0;
  o.hint_elevation_deg = 10.0;
  try {
    estimate_anchor_range(s.cloud, s.rig, o);
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kInput);
    EXPECT_NE(std::string(e.what()).find("no anchor cluster"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("hint"), std::string::npos) << e.what();
  }
}

// An exact hint at an anchor on its tripod, and a small panel far behind it
// just beside the line of sight (a facade's fragment between a tree and the
// sky): the legs pull the anchor's centroid off the hint by more than the
// panel's, but the hint falls on the anchor itself.
TEST(LidarAnchor, HintPicksTheClusterItFallsOnNotTheNearestCentroid) {
  sim::ScanScene scene;
  scene.ground_height_m = kGroundHeightM;
  scene.anchor = anchor_at(14.0, 0.0, sim::AnchorShape::kBox, 1.3);
  // 0.3 m square at 40 m, its centre 0.5° beside the anchor's line of sight.
  sim::ScanPanel fragment;
  fragment.x_m = 40.0;
  const double sight_z_m = 40.0 / 14.0 * scene.anchor->center_m[2];
  const double side_m = -40.0 * std::tan(0.5 * M_PI / 180.0);
  fragment.y0_m = side_m - 0.15, fragment.y1_m = side_m + 0.15;
  fragment.z0_m = sight_z_m - 0.15, fragment.z1_m = sight_z_m + 0.15;
  scene.panels.push_back(fragment);
  const sim::LidarPose pose = rig_pose();
  const io::PointCloud cloud = scan_cloud(scene, pose, 11);
  const sim::SensorDirection d = sim::sensor_direction(pose, scene.anchor->center_m);
  const double az = d.azimuth_deg * M_PI / 180.0, el = d.elevation_deg * M_PI / 180.0;
  const Vector3d hint(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));

  // The premise: the fragment's centroid lies nearer the hint than the
  // anchor's (with its tripod legs).
  Vector3d near_sum = Vector3d::Zero(), far_sum = Vector3d::Zero();
  int near_n = 0, far_n = 0;
  for (const auto& p : cloud.points) {
    const Vector3d v(p.x_m, p.y_m, p.z_m);
    if (v.norm() > 30) {
      far_sum += v, ++far_n;
    } else if (v.norm() > 10 && v.norm() < 20 && std::abs(v.y()) < 0.6 &&
               v.z() > -kGroundHeightM + 0.1) {
      near_sum += v, ++near_n;
    }
  }
  ASSERT_GT(far_n, 5);
  ASSERT_GT(near_n, 50);
  auto angle_deg = [&](const Vector3d& v) {
    return std::atan2(v.cross(hint).norm(), v.dot(hint)) * 180.0 / M_PI;
  };
  ASSERT_LT(angle_deg(far_sum / far_n), angle_deg(near_sum / near_n));

  AnchorRangeOptions o;
  o.selection = AnchorSelection::kHint;
  o.hint_azimuth_deg = d.azimuth_deg;
  o.hint_elevation_deg = d.elevation_deg;
  const AnchorRange r = estimate_anchor_range(cloud, rig_for(pose), o);
  EXPECT_EQ(r.cluster_count, 2u);
  EXPECT_NEAR(r.ground_range_m, true_foot_range(*scene.anchor), 0.05);
}

// Indoors, far down a hall: the ceiling, 1.2 m above the sensor, is nearer
// than the floor and holds more returns, but the ground is below the camera.
TEST(LidarAnchor, TheCeilingIsNotTheGround) {
  sim::ScanScene scene;
  scene.ground_height_m = kGroundHeightM;
  sim::ScanPlane ceiling;
  ceiling.point_m = {0.0, 0.0, 1.2};
  ceiling.normal = {0.0, 0.0, -1.0};
  scene.walls.push_back(ceiling);
  scene.anchor = anchor_at(30.0, 0.5, sim::AnchorShape::kBox);
  const sim::LidarPose pose = rig_pose();
  const AnchorRange r = estimate_anchor_range(scan_cloud(scene, pose, 5), rig_for(pose));
  EXPECT_NEAR(r.ground_range_m, true_foot_range(*scene.anchor), 0.05);
}

TEST(LidarAnchor, HighestReflectivityPicksTheBrightBox) {
  const ClutterScene s = clutter_scene();
  AnchorRangeOptions o;
  o.selection = AnchorSelection::kHighestReflectivity;
  const AnchorRange r = estimate_anchor_range(s.cloud, s.rig, o);
  EXPECT_NEAR(r.ground_range_m, s.second_foot_range_m, 0.05);
  EXPECT_FALSE(r.ambiguous) << r.ambiguity_reason;  // 240 against 160
}

TEST(LidarAnchor, NoAnchorFails) {
  sim::ScanScene scene;
  scene.ground_height_m = kGroundHeightM;
  sim::ScanPlane wall;
  wall.point_m = {15.0, 0.0, 0.0};
  wall.normal = {-1.0, 0.0, 0.0};
  scene.walls.push_back(wall);
  const sim::LidarPose pose = rig_pose();
  const io::PointCloud cloud = scan_cloud(scene, pose, 3, 1.0);
  try {
    estimate_anchor_range(cloud, rig_for(pose));
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kInput);
    EXPECT_NE(std::string(e.what()).find("no anchor cluster"), std::string::npos) << e.what();
  }
}

// Hand-built: level ground 1.4 m below the sensor, two boxes.
io::PointCloud two_boxes(double azimuth_a_deg, double azimuth_b_deg, double distance_m) {
  CloudBuilder b(1.5e5, 0.02, 9);
  for (double x = 1.0; x < 25.0; x += 0.5) {
    b.add_patch(Vector3d(x, -8.0, -1.4), Vector3d(0.5, 0, 0), Vector3d(0, 16.0, 0), 30);
  }
  for (double az : {azimuth_a_deg, azimuth_b_deg}) {
    const double a = az * M_PI / 180.0;
    b.add_box(Vector3d(distance_m * std::cos(a), distance_m * std::sin(a), -1.4 + 0.7),
              Vector3d(0.4, 0.4, 0.4), 0.0, Vector3d::UnitZ(), 150);
  }
  return b.cloud();
}

TEST(LidarAnchor, TwoEquallyPlausibleClustersAreAmbiguous) {
  const io::Rig rig = rig_with_lidar(Vector3d(0, 0, 0));
  const AnchorRange r = estimate_anchor_range(two_boxes(-6.0, 6.0, 10.0), rig);
  EXPECT_TRUE(r.ambiguous);
  EXPECT_NE(r.ambiguity_reason.find("nearest_to_optical_axis"), std::string::npos);
  EXPECT_EQ(r.cluster_count, 2u);

  const AnchorRange clear = estimate_anchor_range(two_boxes(0.5, 12.0, 10.0), rig);
  EXPECT_FALSE(clear.ambiguous) << clear.ambiguity_reason;
  const double foot =
      Vector3d(10.0 * std::cos(0.5 * M_PI / 180), 10.0 * std::sin(0.5 * M_PI / 180), -1.4).norm();
  EXPECT_NEAR(clear.ground_range_m, foot, 0.05);
}

// Not our simulator: a sloping ground (6 deg, rising to the left and ahead),
// even-area sampling at another density, a yawed box standing on the floor
// with no tripod, a lamp post, and a PCD file written and read through PCL.
TEST(LidarAnchor, HandBuiltCloudWithTiltedGroundFromPcd) {
  fbd::testing::TempDir dir;
  const Vector3d up =
      (Eigen::AngleAxisd(6.0 * M_PI / 180, Vector3d(1, -1, 0).normalized()) * Vector3d::UnitZ());
  const Vector3d origin(0, 0, -1.3);  // ground point below the sensor
  const Vector3d e1 = up.unitOrthogonal(), e2 = up.cross(e1);
  CloudBuilder b(4.0e4, 0.02, 21);
  for (int i = -40; i < 40; ++i) {
    for (int j = -40; j < 40; ++j) {
      const Vector3d corner = origin + 0.5 * i * e1 + 0.5 * j * e2;
      if ((corner - origin).norm() < 1.0 || corner.x() < 0) continue;
      b.add_patch(corner, 0.5 * e1, 0.5 * e2, 12);
    }
  }
  // Box centre 14 m ahead, 0.5 m right, 0.3 m above the sloping floor.
  Vector3d foot(14.0, -0.5, 0.0);
  foot.z() = origin.z() - (up.x() * foot.x() + up.y() * foot.y()) / up.z();  // on the plane
  const Vector3d centre = foot + 0.3 * up;
  b.add_box(centre, Vector3d(0.6, 0.6, 0.6), 35.0, up, 90);
  b.add_box(Vector3d(9.0, 4.0, 0.5), Vector3d(0.15, 0.15, 3.6), 0.0, Vector3d::UnitZ(), 70);
  const io::Rig rig = rig_with_lidar(Vector3d(0.02, 0.1, -0.05));
  const auto path = dir / "anchor.pcd";
  io::write_point_cloud_pcd(path, b.cloud());

  const AnchorRange r = estimate_anchor_range_file(path, rig);
  const Eigen::Vector3d t(0.02, 0.1, -0.05);
  Eigen::Matrix3d rot;
  rot << 0, -1, 0, 0, 0, -1, 1, 0, 0;
  const Vector3d centre_camera = rot * centre + t;
  EXPECT_NEAR(r.ground_range_m, (rot * foot + t).norm(), 0.05);
  EXPECT_NEAR(r.range_m, centre_camera.norm(), 0.05)
      << "estimated centre " << r.center_camera_m[0] << " " << r.center_camera_m[1] << " "
      << r.center_camera_m[2] << ", true " << centre_camera.transpose();
  const Vector3d up_camera = rot * up;
  EXPECT_GT(Vector3d(r.ground_plane[0], r.ground_plane[1], r.ground_plane[2]).dot(up_camera),
            std::cos(0.5 * M_PI / 180));
  EXPECT_FALSE(r.ambiguous) << r.ambiguity_reason;
}

TEST(LidarAnchor, FileErrorsNameTheFile) {
  fbd::testing::TempDir dir;
  CloudBuilder b(4.0e4, 0.02, 2);
  for (double x = 1.0; x < 20.0; x += 1.0) {
    b.add_patch(Vector3d(x, -5.0, -1.4), Vector3d(1.0, 0, 0), Vector3d(0, 10.0, 0), 30);
  }
  const auto path = dir / "ground_only.csv";
  io::write_point_cloud_csv(path, b.cloud());
  try {
    estimate_anchor_range_file(path, rig_with_lidar(Vector3d::Zero()));
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kInput);
    EXPECT_EQ(e.subject(), path.string());
    EXPECT_NE(std::string(e.what()).find("no anchor cluster"), std::string::npos) << e.what();
  }
}

TEST(LidarAnchor, BadOptionsAreInputErrors) {
  const io::PointCloud cloud = two_boxes(0.0, 10.0, 8.0);
  const io::Rig rig = rig_with_lidar(Vector3d::Zero());
  AnchorRangeOptions o;
  o.selection = AnchorSelection::kHint;  // without a hint
  EXPECT_THROW(estimate_anchor_range(cloud, rig, o), Error);
  o = {};
  o.max_range_m = 0.1;  // below min_range_m
  EXPECT_THROW(estimate_anchor_range(cloud, rig, o), Error);
}

TEST(LidarAnchor, DisagreementWithMeasuredDistance) {
  AnchorRange r;
  r.ground_range_m = 10.3;
  EXPECT_NEAR(report_distance_disagreement(r, 10.0, "clip7"), 0.3, 1e-12);
  EXPECT_NEAR(report_distance_disagreement(r, 10.4, "clip7"), -0.1, 1e-12);
}

}  // namespace
}  // namespace fbd::lidar
