#include "fbd/sim/scene_scan.h"

namespace fbd::sim {
namespace {

// Reflectivities on the Livox scale (0–150 diffuse): painted walls and
// facades brighter than bark and leaves.
constexpr uint8_t kBackdropReflectivity = 60;
constexpr uint8_t kCeilingReflectivity = 70;
constexpr uint8_t kTrunkReflectivity = 20;
constexpr uint8_t kFoliageReflectivity = 35;
constexpr uint8_t kClutterReflectivity = 50;

}  // namespace

ScanScene scan_scene_of(const SceneParams& params, const CameraModel& camera) {
  // World (x right, y down, z forward) → scan (x forward, y left, z up):
  // x_s = z_w, y_s = −x_w, z_s = −y_w; the floor is y_w = ground_y_m.
  const double gy = params.ground_y_m;
  ScanScene scan;
  scan.ground_height_m = gy;
  scan.ground_max_x_m = params.backdrop_depth_m;  // seen through the sky between facades: none
  ScanPlane back;
  back.point_m = {params.backdrop_depth_m, 0.0, 0.0};
  back.normal = {-1.0, 0.0, 0.0};
  back.reflectivity = kBackdropReflectivity;
  if (is_indoor(params.environment)) {
    ScanPlane ceiling;
    ceiling.point_m = {0.0, 0.0, params.ceiling_height_m - gy};
    ceiling.normal = {0.0, 0.0, -1.0};
    ceiling.reflectivity = kCeilingReflectivity;
    scan.walls.push_back(ceiling);
  } else {
    back.solid_at = [params, gy](const Vec3& p) {
      return !backdrop_is_sky(params, -p[1], gy + p[2]);
    };
  }
  scan.walls.push_back(back);

  for (const TreeShape& tree : scene_trees(params, camera)) {
    ScanPanel trunk;
    trunk.x_m = tree.depth_m;
    trunk.y0_m = -tree.x_m - 0.5 * tree.trunk_width_m;
    trunk.y1_m = -tree.x_m + 0.5 * tree.trunk_width_m;
    trunk.z0_m = -gy;
    trunk.z1_m = tree.trunk_height_m - gy;
    trunk.reflectivity = kTrunkReflectivity;
    scan.panels.push_back(trunk);
    for (const TreeShape::Disc& d : tree.crown) {
      ScanPanel leaves;
      leaves.disc = true;
      leaves.x_m = tree.depth_m;
      leaves.y_m = -(tree.x_m + d.dx_m);
      leaves.z_m = tree.trunk_height_m - gy - d.dy_m;
      leaves.radius_m = d.radius_m;
      leaves.reflectivity = kFoliageReflectivity;
      scan.panels.push_back(leaves);
    }
  }

  for (const ClutterItem& c : params.clutter) {
    const double x0 = c.x_m - 0.5 * c.width_m, x1 = c.x_m + 0.5 * c.width_m;
    const double top_y = gy - c.height_m;
    if (c.kind == ClutterKind::kBox) {
      ScanBlock b;
      b.min_m = {c.depth_m, -x1, -gy};
      b.max_m = {c.depth_m + c.length_m, -x0, -top_y};
      b.reflectivity = kClutterReflectivity;
      scan.blocks.push_back(b);
    } else {  // the renderer draws a pole as its front face
      ScanPanel pole;
      pole.x_m = c.depth_m;
      pole.y0_m = -x1;
      pole.y1_m = -x0;
      pole.z0_m = -gy;
      pole.z1_m = -top_y;
      pole.reflectivity = kClutterReflectivity;
      scan.panels.push_back(pole);
    }
  }
  return scan;
}

}  // namespace fbd::sim
