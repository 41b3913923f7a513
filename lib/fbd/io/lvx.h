#pragma once
// Livox recordings: LVX v1.0/v1.1 (Livox Viewer 0.x/1.x, Livox SDK) and LVX2
// (Livox Viewer 2). Layouts and checks are described in docs/lidar-formats.md.
#include <cstdint>
#include <filesystem>
#include <vector>

#include "fbd/io/point_cloud.h"

namespace fbd::io {

// True when the file starts with the Livox signature (any LVX version).
bool is_lvx_file(const std::filesystem::path& path);

// Reads an LVX v1.x or LVX2 file. Extrinsics are applied to the points of every
// device whose extrinsic is enabled. Throws fbd::Error (input) naming the file
// and the reason for a bad signature, magic or version, truncated headers or
// frames, offsets past the end or going backwards, and packages that do not fit.
LidarRecording read_lvx(const std::filesystem::path& path);

struct LvxWriteOptions {
  uint32_t frame_duration_ms = 50;
  uint32_t point_rate_hz = 100000;  // spaces package timestamps (Mid-70: 100 000 points/s)
};

// Writes LVX v1.1 with one device, point data type 2 (Cartesian int32 mm,
// reflectivity, tag), 96 points per package. Package k of a frame is stamped
// frame.timestamp_ns + 96 k / point_rate_hz; a frame whose point count is not a
// multiple of 96 is padded with no-return points. Written via fbd::AtomicFile.
void write_lvx(const std::filesystem::path& path, const LidarDeviceInfo& device,
               const std::vector<LidarFrame>& frames, const LvxWriteOptions& options = {});

}  // namespace fbd::io
