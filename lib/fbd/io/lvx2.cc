// LVX2 (Livox Viewer 2): like v1 but with a 63-byte device block and packages
// that carry their own data length, so unknown types can be stepped over.
#include <algorithm>
#include <string>

#include "fbd/core/log.h"
#include "fbd/io/lvx_internal.h"

namespace fbd::io::lvx_detail {
namespace {

constexpr size_t kV2DeviceInfoBytes = 63;
constexpr size_t kV2PackageHeaderBytes = 27;

enum V2DataType : uint8_t {
  kImu = 0,
  kCartesianHigh = 1,  // x, y, z int32 mm; reflectivity; tag
  kCartesianLow = 2,   // x, y, z int16 cm; reflectivity; tag
  kSpherical = 3,      // depth uint32 mm; theta, phi uint16 0.01°; reflectivity; tag
};

size_t v2_point_bytes(uint8_t data_type) {
  switch (data_type) {
    case kCartesianHigh:
      return 14;
    case kCartesianLow:
      return 8;
    case kSpherical:
      return 10;
    default:
      return 0;
  }
}

}  // namespace

LidarRecording read_lvx2(const Bytes& b) {
  LidarRecording rec;
  size_t device_count = 0;
  size_t at = read_headers(b, rec, kV2DeviceInfoBytes, &device_count);
  for (size_t d = 0; d < device_count; ++d, at += kV2DeviceInfoBytes) {
    LidarDeviceInfo dev;
    dev.lidar_sn = b.text(at, 16);
    dev.hub_sn = b.text(at + 16, 16);
    dev.device_index = static_cast<uint8_t>(d);
    dev.lidar_id = b.u32(at + 32);
    dev.device_type = b.u8(at + 37);
    dev.extrinsic = read_extrinsic(b, at + 38);
    rec.devices.push_back(dev);
  }

  for (const FrameSpan& span : walk_frames(b, at)) {
    LidarFrame frame;
    frame.frame_index = span.frame_index;
    bool have_timestamp = false;
    size_t p = span.packages_begin;
    while (p < span.end) {
      const std::string where =
          "frame " + std::to_string(span.frame_index) + ", package at byte " + std::to_string(p);
      if (span.end - p < kV2PackageHeaderBytes) {
        b.fail(where + ": package header does not fit before the next frame");
      }
      const uint32_t lidar_id = b.u32(p + 1);
      const uint64_t timestamp = b.u64(p + 7);
      const uint8_t data_type = b.u8(p + 17);
      const size_t length = b.u32(p + 18);
      const size_t data_begin = p + kV2PackageHeaderBytes;
      if (span.end - data_begin < length) {
        b.fail(where + ": package length " + std::to_string(length) +
               " does not fit before the next frame");
      }
      p = data_begin + length;
      const size_t point_bytes = v2_point_bytes(data_type);
      if (point_bytes == 0) {
        if (data_type == kImu) {
          ++rec.imu_packages;
        } else {
          ++rec.unknown_packages;
          log::debug(b.file(), ": ", where, ": unknown data type ", int(data_type), ", skipped");
        }
        continue;
      }
      if (length % point_bytes != 0) {
        b.fail(where + ": package length " + std::to_string(length) + " is not a whole number of " +
               std::to_string(point_bytes) + "-byte points");
      }
      const auto device =
          std::find_if(rec.devices.begin(), rec.devices.end(),
                       [&](const LidarDeviceInfo& d) { return d.lidar_id == lidar_id; });
      if (device == rec.devices.end()) {
        b.fail(where + ": lidar id " + std::to_string(lidar_id) + " is not in the device list");
      }
      if (!have_timestamp) {
        frame.timestamp_ns = timestamp;
        have_timestamp = true;
      }
      const size_t first = frame.points.size();
      for (size_t q = data_begin; q < data_begin + length; q += point_bytes) {
        switch (data_type) {
          case kCartesianHigh:
            frame.points.push_back(
                cartesian_point(b.i32(q), b.i32(q + 4), b.i32(q + 8), b.u8(q + 12)));
            break;
          case kCartesianLow:
            frame.points.push_back(cartesian_point(b.i16(q) * 10.0, b.i16(q + 2) * 10.0,
                                                   b.i16(q + 4) * 10.0, b.u8(q + 6)));
            break;
          case kSpherical:
            frame.points.push_back(
                spherical_point(b.u32(q), b.u16(q + 4), b.u16(q + 6), b.u8(q + 8)));
            break;
        }
      }
      apply_device_extrinsic(*device, frame.points, first);
    }
    rec.frames.push_back(std::move(frame));
  }
  return rec;
}

}  // namespace fbd::io::lvx_detail
