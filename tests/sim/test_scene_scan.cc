// The simulated scan of the renderer's own scene: it returns from the trees,
// the clutter, the ceiling and the facades the camera sees, and not from the
// sky between them.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "fbd/sim/scene_scan.h"

namespace fbd::sim {
namespace {

struct Return {
  Vec3 p_m;  // scan frame; the sensor sits at the camera, level
  ScanSurface surface;
};

std::vector<Return> returns_of(const ScanScene& scene, double duration_s = 1.0) {
  Rng rng = make_rng(7, 0, RngStream::kLidar);
  LivoxScanOptions o;
  o.duration_s = duration_s;
  o.range_noise_m = 0.0;
  const LivoxScan scan = simulate_livox_scan(scene, LidarPose{}, o, rng);
  std::vector<Return> out;
  size_t i = 0;
  for (const auto& f : scan.frames)
    for (const auto& p : f.points) {
      const ScanSurface s = scan.surfaces[i++];
      if (s != ScanSurface::kNone) out.push_back({{p.x_m, p.y_m, p.z_m}, s});
    }
  return out;
}

SceneParams outdoor_params() {
  SceneParams p;
  p.environment = Environment::kCampusPavement;
  p.ground_y_m = 1.4;
  p.backdrop_depth_m = 30.0;
  p.texture_seed = 5;
  return p;
}

TEST(SceneScan, OutdoorsTheTreesReturnAndTheSkyDoesNot) {
  const SceneParams params = outdoor_params();
  const CameraModel camera;
  const std::vector<TreeShape> trees = scene_trees(params, camera);
  ASSERT_GE(trees.size(), 3u);
  const ScanScene scene = scan_scene_of(params, camera);
  const std::vector<Return> hits = returns_of(scene);
  size_t scenery = 0, wall = 0;
  for (const Return& r : hits) {
    if (r.surface == ScanSurface::kWall) {
      ++wall;
      // Facade, never sky: x across is −y, height above the floor z + ground.
      EXPECT_FALSE(backdrop_is_sky(params, -r.p_m[1], params.ground_y_m + r.p_m[2]));
      EXPECT_NEAR(r.p_m[0], params.backdrop_depth_m, 1e-3);
    }
    // The floor ends at the backdrop, as the renderer's does: through the
    // sky between two facades nothing returns.
    if (r.surface == ScanSurface::kGround) {
      EXPECT_LE(r.p_m[0], params.backdrop_depth_m + 1e-3);
    }
    if (r.surface != ScanSurface::kScenery) continue;
    ++scenery;
    // Every scenery return lies on one of the trees' planes.
    const bool on_a_tree = std::any_of(trees.begin(), trees.end(), [&](const TreeShape& t) {
      return std::abs(r.p_m[0] - t.depth_m) < 1e-3;
    });
    EXPECT_TRUE(on_a_tree) << r.p_m[0];
  }
  EXPECT_GT(scenery, 100u);
  EXPECT_GT(wall, 100u);

  // Beams into a crown's middle end on it (or nearer); beams high above the
  // buildings return nothing at all.
  const TreeShape& t =
      *std::min_element(trees.begin(), trees.end(), [](const TreeShape& a, const TreeShape& b) {
        return std::abs(a.x_m) / a.depth_m < std::abs(b.x_m) / b.depth_m;
      });  // the one nearest the axis: the scan's cone is about the camera's view
  const TreeShape::Disc& d = t.crown.front();
  const double y = -(t.x_m + d.dx_m), z = t.trunk_height_m - params.ground_y_m - d.dy_m;
  size_t into_crown = 0;
  for (const Return& r : hits) {
    const double k = t.depth_m / r.p_m[0];  // where the beam crosses the tree's plane
    if (std::hypot(r.p_m[1] * k - y, r.p_m[2] * k - z) > 0.5 * d.radius_m) continue;
    ++into_crown;
    EXPECT_LE(r.p_m[0], t.depth_m + 1e-3);
  }
  EXPECT_GT(into_crown, 0u);
  for (const Return& r : hits) {
    const double elevation_deg = std::atan2(r.p_m[2], r.p_m[0]) * 180.0 / 3.14159265358979;
    // Campus buildings are at most 24 m tall: 22.6 m above the sensor at 30 m is 37°.
    EXPECT_LT(elevation_deg, 37.5);
  }
}

TEST(SceneScan, IndoorsTheCeilingReturns) {
  SceneParams params = outdoor_params();
  params.environment = Environment::kApartment;
  params.backdrop_depth_m = 6.0;
  params.ceiling_height_m = 2.6;
  const ScanScene scene = scan_scene_of(params, CameraModel{});
  size_t ceiling = 0;
  for (const Return& r : returns_of(scene)) {
    EXPECT_LE(r.p_m[2], params.ceiling_height_m - params.ground_y_m + 1e-3);
    EXPECT_LE(r.p_m[0], params.backdrop_depth_m + 1e-3);
    if (std::abs(r.p_m[2] - (params.ceiling_height_m - params.ground_y_m)) < 1e-3) ++ceiling;
  }
  EXPECT_GT(ceiling, 100u);
  EXPECT_TRUE(scene_trees(params, CameraModel{}).empty());
}

TEST(SceneScan, ClutterBoxesAndPolesReturnAtTheirFrontFaces) {
  SceneParams params = outdoor_params();
  params.environment = Environment::kOfficeBuilding;  // indoor: no trees to confuse
  params.backdrop_depth_m = 20.0;
  ClutterItem box;
  box.kind = ClutterKind::kBox;
  box.x_m = 0.0;
  box.depth_m = 6.0;
  box.width_m = 1.0;
  box.height_m = 0.8;
  box.length_m = 0.5;
  ClutterItem pole;
  pole.kind = ClutterKind::kPole;
  pole.x_m = 2.0;
  pole.depth_m = 8.0;
  pole.width_m = 0.2;
  pole.height_m = 2.0;
  params.clutter = {box, pole};
  const ScanScene scene = scan_scene_of(params, CameraModel{});
  size_t box_face = 0, pole_face = 0;
  for (const Return& r : returns_of(scene, 2.0)) {
    if (r.surface != ScanSurface::kScenery) continue;
    // The box's front face (x = 6 ahead, across −0.5..0.5, floor to 0.8 m up)
    // or its top; the pole's face at x = 8, across −2.1..−1.9 (left is +y).
    const bool on_box =
        r.p_m[0] > 6.0 - 1e-3 && r.p_m[0] < 6.5 + 1e-3 && std::abs(r.p_m[1]) < 0.5 + 1e-3;
    const bool on_pole =
        std::abs(r.p_m[0] - 8.0) < 1e-3 && r.p_m[1] > -2.1 - 1e-3 && r.p_m[1] < -1.9 + 1e-3;
    EXPECT_TRUE(on_box || on_pole) << r.p_m[0] << " " << r.p_m[1] << " " << r.p_m[2];
    box_face += std::abs(r.p_m[0] - 6.0) < 1e-3;
    pole_face += on_pole;
  }
  EXPECT_GT(box_face, 50u);
  EXPECT_GT(pole_face, 5u);
}

TEST(SceneScan, TheSensorDirectionOfAPointAheadAndAbove) {
  LidarPose pose;
  pose.pitch_deg = 10.0;  // turned down: a point level ahead is 10° up in its frame
  const SensorDirection d = sensor_direction(pose, {10.0, 0.0, 0.0});
  EXPECT_NEAR(d.azimuth_deg, 0.0, 1e-9);
  EXPECT_NEAR(d.elevation_deg, 10.0, 1e-9);
  const SensorDirection left = sensor_direction(LidarPose{}, {5.0, 5.0, 0.0});
  EXPECT_NEAR(left.azimuth_deg, 45.0, 1e-9);
}

}  // namespace
}  // namespace fbd::sim
