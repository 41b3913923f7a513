#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "fbd/core/error.h"
#include "fbd/sim/camera_model.h"
#include "fbd/sim/catalog.h"
#include "fbd/sim/trajectory.h"

namespace fbd::sim {
namespace {

constexpr double kPi = 3.14159265358979323846;

TEST(SimCatalog, Has23ObjectsCoveringSixMaterials) {
  const auto& objects = object_catalog();
  ASSERT_EQ(objects.size(), 23u);
  std::set<std::string> names;
  std::set<Material> materials;
  for (const ObjectSpec& o : objects) {
    names.insert(o.name);
    materials.insert(o.material);
    EXPECT_GT(o.mass_kg, 0.0) << o.name;
    EXPECT_GE(o.restitution, 0.0) << o.name;
    EXPECT_LT(o.restitution, 1.0) << o.name;
    EXPECT_EQ(o.soft, o.contact_duration_s > 0.0) << o.name;
  }
  EXPECT_EQ(names.size(), 23u);
  EXPECT_EQ(materials.size(), 6u);
  EXPECT_EQ(find_object("tennis_ball").material, Material::kRubber);
  EXPECT_EQ(find_human_motion("hammer").kind, MotionKind::kHammer);
}

TEST(SimCatalog, UnknownObjectIsInputErrorListingValidNames) {
  try {
    find_object("bowling_ball");
    FAIL() << "expected fbd::Error";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kInput);
    EXPECT_NE(std::string(e.what()).find("bowling_ball"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("basketball"), std::string::npos);
  }
  EXPECT_THROW(find_human_motion("running"), Error);
}

DropParams basic_drop() {
  DropParams p;
  p.ground_y_m = 1.4;
  p.depth_m = 4.0;
  p.drop_height_m = 1.0;
  p.release_s = 0.1;
  p.horizontal_speed_mps = 0.3;
  p.spin_radps = 0.0;
  p.end_s = 6.0;
  return p;
}

TEST(SimTrajectory, DropContactsTouchTheFloorExactly) {
  Rng rng = make_rng(7, 0, RngStream::kPhysics);
  const Trajectory traj = make_drop_trajectory(find_object("basketball"), basic_drop(), rng);
  const auto& contacts = traj.contacts();
  ASSERT_GE(contacts.size(), 3u);
  // Free fall of the lowest point over 1 m: t = sqrt(2h/g).
  EXPECT_NEAR(contacts[0].t_s, 0.1 + std::sqrt(2.0 / 9.81), 1e-12);
  EXPECT_NEAR(contacts[0].impact_speed_mps, std::sqrt(2.0 * 9.81 * 1.0), 1e-9);
  for (const Contact& c : contacts) {
    EXPECT_NEAR(traj.clearance_m(c.t_s), 0.0, 1e-9) << c.t_s;
    EXPECT_GT(traj.clearance_m(c.t_s - 1e-3), 0.0) << c.t_s;
    EXPECT_NEAR(c.position_m.y(), 1.4, 1e-12);
  }
  EXPECT_EQ(contacts.back().kind, ContactKind::kSettle);
  for (double t = 0.0; t < 6.0; t += 1e-3) ASSERT_GE(traj.clearance_m(t), -1e-9) << t;
}

TEST(SimTrajectory, ApexHeightsFollowRestitutionSquared) {
  DropParams p = basic_drop();
  p.restitution_jitter = 0.0;
  p.horizontal_speed_mps = 0.0;
  Rng rng = make_rng(1, 0, RngStream::kPhysics);
  const ObjectSpec& ball = find_object("rubber_ball");
  const Trajectory traj = make_drop_trajectory(ball, p, rng);
  const auto& c = traj.contacts();
  ASSERT_GE(c.size(), 4u);
  std::vector<double> apex;
  for (size_t k = 0; k + 1 < c.size(); ++k) {
    double best = 0.0;
    for (double t = c[k].t_s; t < c[k + 1].t_s; t += 2e-5)
      best = std::max(best, traj.clearance_m(t));
    apex.push_back(best);
  }
  const double e2 = ball.restitution * ball.restitution;
  EXPECT_NEAR(apex[0], e2 * 1.0, 2e-3);
  for (size_t k = 0; k + 1 < apex.size() && apex[k + 1] > 0.01; ++k)
    EXPECT_NEAR(apex[k + 1] / apex[k], e2, 0.01) << k;
}

TEST(SimTrajectory, SoftObjectSquashesOnlyDuringContact) {
  Rng rng = make_rng(3, 0, RngStream::kPhysics);
  const ObjectSpec& ball = find_object("basketball");
  const Trajectory traj = make_drop_trajectory(ball, basic_drop(), rng);
  const Contact& c = traj.contacts().front();
  ASSERT_GT(c.duration_s, 0.0);
  EXPECT_DOUBLE_EQ(traj.pose(c.t_s - 1e-4).squash, 1.0);
  EXPECT_LT(traj.pose(c.t_s + 0.5 * c.duration_s).squash, 0.95);
  EXPECT_NEAR(traj.clearance_m(c.t_s + 0.5 * c.duration_s), 0.0, 1e-12);
  EXPECT_GT(traj.clearance_m(c.t_s + c.duration_s + 2e-3), 0.0);
  EXPECT_DOUBLE_EQ(traj.pose(c.t_s + c.duration_s + 1e-4).squash, 1.0);
}

TEST(SimTrajectory, SpinningBoxContactsAreExactAndNeverPenetrate) {
  DropParams p = basic_drop();
  p.spin_radps = 9.0;
  p.initial_roll_rad = 0.3;
  Rng rng = make_rng(11, 2, RngStream::kPhysics);
  const Trajectory traj = make_drop_trajectory(find_object("wooden_block"), p, rng);
  ASSERT_GE(traj.contacts().size(), 2u);
  for (const Contact& c : traj.contacts()) {
    EXPECT_NEAR(traj.clearance_m(c.t_s), 0.0, 1e-9);
    EXPECT_GT(traj.clearance_m(c.t_s - 5e-4), 0.0);
  }
  // Rotation changes at a bounce.
  const Contact& first = traj.contacts().front();
  const double w_before =
      (traj.pose(first.t_s - 1e-4).roll_rad - traj.pose(first.t_s - 2e-4).roll_rad) / 1e-4;
  const double w_after =
      (traj.pose(first.t_s + 2e-4).roll_rad - traj.pose(first.t_s + 1e-4).roll_rad) / 1e-4;
  EXPECT_NEAR(w_before, 9.0, 1e-6);
  EXPECT_GT(std::abs(w_after - w_before), 0.5);
  for (double t = 0.0; t < 6.0; t += 5e-4) ASSERT_GE(traj.clearance_m(t), -1e-9) << t;
}

TEST(SimTrajectory, SlidingComesToRestOnAFace) {
  DropParams p = basic_drop();
  p.horizontal_speed_mps = 1.5;
  p.drop_height_m = 0.3;
  p.spin_radps = 2.0;
  Rng rng = make_rng(5, 0, RngStream::kPhysics);
  const ObjectSpec& brick = find_object("wooden_brick");
  const Trajectory traj = make_drop_trajectory(brick, p, rng);
  const Contact& last = traj.contacts().back();
  ASSERT_EQ(last.kind, ContactKind::kSettle);
  const Pose early = traj.pose(last.t_s + 0.01);
  const Pose a = traj.pose(last.t_s + 2.0), b = traj.pose(last.t_s + 3.0);
  EXPECT_GT(a.position_m.x(), early.position_m.x());  // it slid forward first
  EXPECT_NEAR((a.position_m - b.position_m).norm(), 0.0, 1e-12);
  EXPECT_NEAR(std::remainder(a.roll_rad, 0.5 * kPi), 0.0, 1e-9);
  EXPECT_NEAR(traj.clearance_m(last.t_s + 2.0), 0.0, 1e-12);
  // Friction deceleration mu*g: the slide is v^2 / (2 mu g) long for the speed left.
  const Pose s0 = traj.pose(last.t_s + 1e-6), s1 = traj.pose(last.t_s + 2e-6);
  const double v = (s1.position_m.x() - s0.position_m.x()) / 1e-6;
  EXPECT_NEAR(a.position_m.x() - s0.position_m.x(), v * v / (2 * brick.friction * 9.81), 1e-4);
}

TEST(SimTrajectory, SameSeedSameContactsDifferentSeedDiffers) {
  DropParams p = basic_drop();
  p.spin_radps = std::nan("");
  auto run = [&](uint64_t seed) {
    Rng rng = make_rng(seed, 4, RngStream::kPhysics);
    return make_drop_trajectory(find_object("tennis_ball"), p, rng).contacts();
  };
  const auto a = run(1), b = run(1), c = run(2);
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) EXPECT_EQ(a[i].t_s, b[i].t_s);
  bool differs = a.size() != c.size();
  for (size_t i = 1; !differs && i < a.size(); ++i) differs = a[i].t_s != c[i].t_s;
  EXPECT_TRUE(differs);
}

TEST(SimTrajectory, BadDropParametersAreInputErrors) {
  DropParams p = basic_drop();
  p.depth_m = -1.0;
  Rng rng(1);
  EXPECT_THROW(make_drop_trajectory(find_object("basketball"), p, rng), Error);
}

class SimTrajectoryDirection : public ::testing::TestWithParam<int> {};

TEST_P(SimTrajectoryDirection, WalkingHeelStrikesAtExactTimesThenFootRests) {
  WalkParams p;
  p.end_s = 3.0;
  p.direction = GetParam();
  Rng rng = make_rng(2, 0, RngStream::kPhysics);
  const Trajectory traj = make_walking_trajectory(find_human_motion("walking"), p, rng);
  ASSERT_EQ(traj.body_count(), 2);
  const auto& contacts = traj.contacts();
  ASSERT_GE(contacts.size(), 4u);
  EXPECT_DOUBLE_EQ(contacts[0].t_s, p.first_strike_s);
  std::set<double> speeds;
  for (size_t i = 0; i < contacts.size(); ++i) {
    const Contact& c = contacts[i];
    EXPECT_EQ(c.kind, ContactKind::kHeelStrike);
    if (i > 0) {
      EXPECT_NE(c.body, contacts[i - 1].body);  // feet alternate
    }
    EXPECT_NEAR(traj.clearance_m(c.t_s, c.body), 0.0, 1e-12);
    EXPECT_GT(traj.clearance_m(c.t_s - 5e-3, c.body), 0.0);
    // Heel descends at the recorded speed just before the strike.
    const double dh = traj.clearance_m(c.t_s - 1e-5, c.body) / 1e-5;
    EXPECT_NEAR(dh, c.impact_speed_mps, 0.01);
    speeds.insert(c.impact_speed_mps);
    // The foot is still once it is flat.
    const Pose a = traj.pose(c.t_s + 0.15, c.body), b = traj.pose(c.t_s + 0.25, c.body);
    EXPECT_NEAR((a.position_m - b.position_m).norm(), 0.0, 1e-12);
    EXPECT_NEAR(a.roll_rad, 0.0, 1e-12);
  }
  EXPECT_GT(speeds.size(), 1u);  // the force varies step to step
}

TEST_P(SimTrajectoryDirection, HammerStrikesStopOrReboundAtContact) {
  HammerParams p;
  p.end_s = 3.0;
  p.direction = GetParam();
  Rng rng = make_rng(4, 0, RngStream::kPhysics);
  const Trajectory traj = make_hammer_trajectory(find_human_motion("hammer"), p, rng);
  const auto& contacts = traj.contacts();
  ASSERT_GE(contacts.size(), 3u);
  for (const Contact& c : contacts) {
    EXPECT_NEAR(traj.clearance_m(c.t_s), 0.0, 1e-9);
    EXPECT_GT(traj.clearance_m(c.t_s - 2e-3), 0.0);
    EXPECT_GT(traj.clearance_m(c.t_s + 5e-3), 0.0);  // rebound lifts it off
    const double dt = 1e-6;
    const double speed =
        (traj.pose(c.t_s - dt).position_m - traj.pose(c.t_s - 2 * dt).position_m).norm() / dt;
    EXPECT_NEAR(speed, c.impact_speed_mps, 1e-3 * c.impact_speed_mps);
    const double after =
        (traj.pose(c.t_s + 2 * dt).position_m - traj.pose(c.t_s + dt).position_m).norm() / dt;
    EXPECT_NEAR(after, p.rebound * c.impact_speed_mps, 0.02 * c.impact_speed_mps);
  }
  EXPECT_NE(contacts[0].impact_speed_mps, contacts[1].impact_speed_mps);
  for (double t = 0.0; t < 3.0; t += 1e-3) ASSERT_GE(traj.clearance_m(t), -1e-9) << t;
}

INSTANTIATE_TEST_SUITE_P(BothWays, SimTrajectoryDirection, ::testing::Values(1, -1));

TEST(SimCamera, ProjectionMatchesHandCalculation) {
  CameraOptions o;
  o.width_px = 640;
  o.height_px = 360;
  o.hfov_deg = 60.0;
  const CameraModel cam(o);
  const double f = 320.0 / std::tan(30.0 * kPi / 180.0);  // 554.256
  EXPECT_NEAR(cam.focal_px(), f, 1e-9);
  Eigen::Vector2d px;
  ASSERT_TRUE(cam.project({1.0, 0.5, 10.0}, &px));
  EXPECT_NEAR(px.x(), 319.5 + f * 0.1, 1e-9);
  EXPECT_NEAR(px.y(), 179.5 + f * 0.05, 1e-9);
  EXPECT_FALSE(cam.project({0.0, 0.0, -1.0}, &px));

  o.zoom = 4.0;
  const CameraModel tele(o);
  ASSERT_TRUE(tele.project({1.0, 0.5, 10.0}, &px));
  EXPECT_NEAR(px.x(), 319.5 + 4 * f * 0.1, 1e-9);

  // Pitched down by atan(1.4/5): the floor point 5 m ahead lands on the centre.
  o.zoom = 1.0;
  o.pitch_deg = std::atan2(1.4, 5.0) * 180.0 / kPi;
  const CameraModel pitched(o);
  ASSERT_TRUE(pitched.project({0.0, 1.4, 5.0}, &px));
  EXPECT_NEAR(px.x(), 319.5, 1e-9);
  EXPECT_NEAR(px.y(), 179.5, 1e-9);
  // aim_pitch_deg puts it on a chosen row.
  o.pitch_deg = aim_pitch_deg(o, 1.4, 5.0, 0.75);
  ASSERT_TRUE(CameraModel(o).project({0.0, 1.4, 5.0}, &px));
  EXPECT_NEAR(px.y(), 0.75 * 359, 1e-6);
}

TEST(SimCamera, RollingShutterRowOffsetAndValidation) {
  CameraOptions o;
  o.readout_s = 0.004;
  o.height_px = 400;
  const CameraModel cam(o);
  EXPECT_DOUBLE_EQ(cam.row_time_offset_s(0), 0.0);
  EXPECT_DOUBLE_EQ(cam.row_time_offset_s(100), 0.001);
  o.zoom = 0.5;
  EXPECT_THROW(CameraModel{o}, Error);
}

}  // namespace
}  // namespace fbd::sim
