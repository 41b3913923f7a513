#pragma once
// A simulated Livox Mid-70 recording of the anchor scene: the sensor's
// non-repetitive rosette scan ray-cast against a ground plane, optional walls,
// the scenery (flat panels facing the sensor, boxes) and the anchor target on
// its tripod, with range noise and per-surface reflectivity. The output is
// the frame list write_lvx takes.
//
// Frames: the scene frame has its origin at the camera, x forward, y left,
// z up (Livox axes). LidarPose places the sensor in it the way Livox
// extrinsics do: p_scene = R(roll, pitch, yaw) p_sensor + position, so the
// same numbers can go into rig.toml or into an LVX device's extrinsic.
// Points are returned in the sensor frame, as the real sensor records them.
#include <array>
#include <cstdint>
#include <functional>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "fbd/io/point_cloud.h"
#include "fbd/sim/rng.h"

namespace fbd::sim {

using Vec3 = std::array<double, 3>;

// A plane through `point_m` with normal `normal` (any length): everywhere,
// or only where `solid_at` says so (a backdrop of facades with sky between).
struct ScanPlane {
  Vec3 point_m = {10.0, 0.0, 0.0};
  Vec3 normal = {-1.0, 0.0, 0.0};
  uint8_t reflectivity = 60;
  std::function<bool(const Vec3& p_m)> solid_at;  // empty: solid everywhere
};

// A flat shape at one distance ahead (x = x_m), facing the sensor's forward
// axis: a rectangle, or a disc of radius_m about (y_m, z_m). The renderer
// draws trees and poles so.
struct ScanPanel {
  double x_m = 10.0;
  bool disc = false;
  double y_m = 0.0, z_m = 0.0, radius_m = 0.5;            // disc
  double y0_m = 0.0, y1_m = 0.0, z0_m = 0.0, z1_m = 0.0;  // rectangle
  uint8_t reflectivity = 40;
};

// An axis-aligned box (scene frame) from min_m to max_m.
struct ScanBlock {
  Vec3 min_m = {0.0, 0.0, 0.0};
  Vec3 max_m = {0.0, 0.0, 0.0};
  uint8_t reflectivity = 60;
};

enum class AnchorShape { kBox, kCone };

// The anchor target: a box (edges size_m) or an upright cone (base diameter
// size_m[0], height size_m[2]), centred on center_m, optionally on a tripod
// whose three legs reach from its underside to the ground.
struct ScanAnchor {
  AnchorShape shape = AnchorShape::kBox;
  Vec3 center_m = {8.0, 0.0, 0.0};
  Vec3 size_m = {0.4, 0.4, 0.4};
  double yaw_deg = 0.0;  // box turned about the vertical
  bool on_tripod = true;
  double leg_radius_m = 0.015;
  double leg_spread_m = 0.45;  // horizontal distance of each foot from the centre
  uint8_t reflectivity = 160;
  uint8_t tripod_reflectivity = 20;
};

struct ScanScene {
  double ground_height_m = 1.5;  // the ground is the plane z = -ground_height_m
  // The ground ends this far ahead (x); the renderer's floor stops at its backdrop.
  double ground_max_x_m = std::numeric_limits<double>::infinity();
  uint8_t ground_reflectivity = 25;
  std::vector<ScanPlane> walls;
  std::vector<ScanPanel> panels;  // scenery
  std::vector<ScanBlock> blocks;  // scenery
  std::optional<ScanAnchor> anchor;
};

struct LidarPose {
  Vec3 position_m = {0.0, 0.0, 0.0};
  double roll_deg = 0.0;
  double pitch_deg = 0.0;
  double yaw_deg = 0.0;
};

struct LivoxScanOptions {
  double duration_s = 2.0;
  double point_rate_hz = 100000.0;  // Mid-70
  uint32_t frame_duration_ms = 50;
  double fov_deg = 70.4;  // full cone angle
  double max_range_m = 260.0;
  double min_range_m = 0.05;        // blind zone
  double range_noise_m = 0.02;      // 1 sigma, along the beam
  double reflectivity_noise = 3.0;  // 1 sigma, reflectivity units
  uint64_t start_time_ns = 0;
  // The two prisms turn in opposite senses at rates with an irrational ratio,
  // so the rosette never closes on itself and fills the field over time.
  double prism_a_hz = 171.7;
  double prism_b_hz = 171.7 * 0.7548776662466927;
};

// What a beam hit; kNone beams are written as (0, 0, 0) no-returns.
enum class ScanSurface : uint8_t { kNone, kGround, kWall, kAnchor, kTripod, kScenery };

struct LivoxScan {
  std::vector<io::LidarFrame> frames;  // whole 96-point packages per frame
  std::vector<ScanSurface> surfaces;   // one per point, frames in order
  double prism_a_phase_rad = 0.0;
  double prism_b_phase_rad = 0.0;
};

// Unit beam direction in the sensor frame at time t_s after the scan start.
Vec3 rosette_direction(double t_s, const LivoxScanOptions& options, double phase_a_rad,
                       double phase_b_rad);

// Scans `scene` from `pose`. Deterministic given the state of `rng` (which
// draws the prism phases, range noise and reflectivity noise).
// Throws fbd::Error (input) for a non-positive duration, rate or frame length.
LivoxScan simulate_livox_scan(const ScanScene& scene, const LidarPose& pose,
                              const LivoxScanOptions& options, Rng& rng);

// Device info for writing a simulated scan: a Mid-70 with extrinsics off.
io::LidarDeviceInfo mid70_device_info(const std::string& serial = "3GGDJ6K00100101");

// Where a scene point lies as the sensor at `pose` sees it: azimuth from its
// x axis towards y and elevation from its x-y plane, in degrees (the
// manifest's anchor hint).
struct SensorDirection {
  double azimuth_deg = 0.0;
  double elevation_deg = 0.0;
};
SensorDirection sensor_direction(const LidarPose& pose, const Vec3& p_scene_m);

// The pose as a Livox extrinsic (enabled), for files that should read back in the scene frame.
io::LidarExtrinsic to_extrinsic(const LidarPose& pose);

// The scan scene frame is the simulator's world frame (trajectory.h: x right,
// y down, z forward, camera at the origin) with its axes renamed the Livox way.
Vec3 scene_from_world(const Vec3& p_world_m);

// p_world = rotation · p_lidar + translation_m, in world axes (x right, y down,
// z forward): rig.toml's lidar→camera transform for a camera with no pitch
// (for a pitched camera, premultiply by the camera-from-world rotation).
struct LidarToWorld {
  std::array<std::array<double, 3>, 3> rotation{};
  Vec3 translation_m{};
};
LidarToWorld lidar_to_world(const LidarPose& pose);

}  // namespace fbd::sim
