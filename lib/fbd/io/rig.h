#pragma once
// rig.toml: the recording rig of a dataset — camera intrinsics for each
// resolution, zoom and shutter (readout, exposure) in use, the LiDAR→camera
// extrinsic and the air temperature. Documented in docs/formats.md.
#include <array>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

namespace fbd::io {

struct CameraIntrinsics {
  std::string name;  // e.g. "640x360_zoom2"
  int width = 0, height = 0;
  double zoom = 1.0;
  double fx_px = 0, fy_px = 0, cx_px = 0, cy_px = 0;
  double rolling_shutter_readout_s = 0;  // top-to-bottom row readout; 0 unknown or global
  double exposure_s = 0;  // per-row exposure; rows are timed at its middle (0 unknown)
};

struct Rig {
  int format_version = 1;
  double temperature_c = 20.0;
  double hfov_deg = 67.0;  // of the bare phone camera (zoom 1)
  // The device's audio track runs late against its video by this (seconds),
  // with the spread of that estimate; measured by calibration at a known
  // distance. Absent from a rig that was never calibrated.
  bool has_av_offset = false;
  double av_offset_s = 0, av_offset_spread_s = 0;
  std::vector<CameraIntrinsics> cameras;
  std::string default_camera;                     // used by clips not listed in clip_camera
  std::map<std::string, std::string> clip_camera;  // clip_id → camera name
  // p_camera = R · p_lidar + t. Camera axes: x right, y down, z forward;
  // Livox axes: x forward, y left, z up.
  std::array<std::array<double, 3>, 3> lidar_to_camera_rotation{
      {{0, -1, 0}, {0, 0, -1}, {1, 0, 0}}};
  std::array<double, 3> lidar_to_camera_translation_m{0, 0, 0};
  std::string lidar_model = "Livox Mid-70";

  // Throws fbd::Error (input) when the clip's camera is unknown.
  const CameraIntrinsics& camera_for(const std::string& clip_id) const;
};

// Intrinsics of a phone camera from its horizontal field of view, for clips
// whose rig file does not describe them.
CameraIntrinsics default_intrinsics(int width, int height, double hfov_deg, double zoom = 1.0);

void write_rig(const std::filesystem::path& path, const Rig& rig);
// Throws fbd::Error (input) naming the file and the key for a malformed rig.
Rig read_rig(const std::filesystem::path& path);

}  // namespace fbd::io
