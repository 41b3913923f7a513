#pragma once
// Point clouds as the LiDAR side of the workbench sees them: plain points in
// metres with a reflectivity byte, the frame-by-frame recording a Livox sensor
// produces, and one reader that accepts every format we meet in the field
// (Livox LVX v1.0/v1.1 and LVX2, PCD, PLY, CSV). Coordinates follow Livox:
// x forward, y left, z up, in the sensor frame unless extrinsics were applied.
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace fbd::io {

struct LidarPoint {
  float x_m = 0.0f;
  float y_m = 0.0f;
  float z_m = 0.0f;
  uint8_t reflectivity = 0;
};

// A Livox-style point with x = y = z = 0 marks a beam that saw nothing.
inline bool is_no_return(const LidarPoint& p) {
  return p.x_m == 0.0f && p.y_m == 0.0f && p.z_m == 0.0f;
}

struct PointCloud {
  std::vector<LidarPoint> points;  // only real returns with finite coordinates
  size_t dropped_no_return = 0;    // (0, 0, 0) points left out
  size_t dropped_non_finite = 0;   // NaN / inf points left out
  std::string format;              // "lvx1.1", "lvx2", "pcd", "ply", "csv"

  size_t dropped_count() const { return dropped_no_return + dropped_non_finite; }
};

// Livox device types as they appear in LVX device info blocks.
enum class LivoxDeviceType : uint8_t {
  kHub = 0,
  kMid40 = 1,  // also Mid-100 (three Mid-40 units)
  kTele15 = 2,
  kHorizon = 3,
  kMid70 = 6,
  kAvia = 7,
};

// Sensor-to-target transform as Livox stores it: p_target = R(roll, pitch, yaw) p + t,
// with R = Rz(yaw) Ry(pitch) Rx(roll). Angles in degrees, translation in metres.
struct LidarExtrinsic {
  bool enabled = false;
  float roll_deg = 0.0f;
  float pitch_deg = 0.0f;
  float yaw_deg = 0.0f;
  float x_m = 0.0f;
  float y_m = 0.0f;
  float z_m = 0.0f;
};

// Applies the extrinsic (regardless of `enabled`); no-return points stay at the origin.
LidarPoint apply_extrinsic(const LidarExtrinsic& extrinsic, const LidarPoint& p);

struct LidarDeviceInfo {
  std::string lidar_sn;  // broadcast code / serial number, up to 16 characters
  std::string hub_sn;    // empty when the sensor was not behind a hub
  uint8_t device_index = 0;
  uint32_t lidar_id = 0;  // LVX2 only
  uint8_t device_type = static_cast<uint8_t>(LivoxDeviceType::kMid70);
  LidarExtrinsic extrinsic;
};

// One recording frame (50 ms for Livox Viewer files). Points keep no-returns as
// (0, 0, 0) so counts match what the sensor sent.
struct LidarFrame {
  int64_t frame_index = 0;
  uint64_t timestamp_ns = 0;  // timestamp of the frame's first point package
  std::vector<LidarPoint> points;
};

struct LidarRecording {
  int version_major = 1;
  int version_minor = 1;
  uint32_t frame_duration_ms = 50;
  std::vector<LidarDeviceInfo> devices;
  std::vector<LidarFrame> frames;
  size_t imu_packages = 0;      // skipped: we only need geometry
  size_t unknown_packages = 0;  // skipped: package data types we do not decode

  size_t point_count() const;  // including no-returns
};

// Merges all frames into one cloud, dropping no-return and non-finite points.
PointCloud merge_frames(const LidarRecording& recording);

// Reads any supported file, chosen by content (LVX signature, PLY/PCD headers)
// and then by extension. Throws fbd::Error (input) naming the file and the reason.
PointCloud read_point_cloud(const std::filesystem::path& path);

// CSV: one point per line, "x,y,z[,reflectivity]" in metres; an optional header line.
PointCloud read_point_cloud_csv(const std::filesystem::path& path);
void write_point_cloud_csv(const std::filesystem::path& path, const PointCloud& cloud);

// PCD and PLY through PCL (fields x, y, z and optionally intensity/reflectivity).
PointCloud read_point_cloud_pcd(const std::filesystem::path& path);
PointCloud read_point_cloud_ply(const std::filesystem::path& path);
void write_point_cloud_pcd(const std::filesystem::path& path, const PointCloud& cloud);
void write_point_cloud_ply(const std::filesystem::path& path, const PointCloud& cloud);

// Writes by extension: .pcd, .ply or .csv (LVX needs frames: see write_lvx).
void write_point_cloud(const std::filesystem::path& path, const PointCloud& cloud);

}  // namespace fbd::io
