#pragma once
// Shared by the LVX v1 and LVX2 readers: bounds-checked little-endian access to
// a file held in memory, the frame walk, and point conversions. Private to fbd_io.
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "fbd/io/point_cloud.h"

namespace fbd::io::lvx_detail {

inline constexpr size_t kPublicHeaderBytes = 24;
inline constexpr size_t kPrivateHeaderBytes = 5;
inline constexpr size_t kFrameHeaderBytes = 24;
inline constexpr uint32_t kMagicCode = 0xAC0EA767u;
inline constexpr char kSignature[] = "livox_tech";

// The whole file and its name, so every check can say which file failed.
class Bytes {
 public:
  Bytes(std::vector<uint8_t> data, std::string file)
      : data_(std::move(data)), file_(std::move(file)) {}

  size_t size() const { return data_.size(); }
  const std::string& file() const { return file_; }

  // Throws fbd::Error (input) naming the file unless [offset, offset + count) lies inside it.
  void require(size_t offset, size_t count, const std::string& what) const;
  [[noreturn]] void fail(const std::string& reason) const;

  uint8_t u8(size_t at) const { return data_[at]; }
  uint16_t u16(size_t at) const { return static_cast<uint16_t>(data_[at] | (data_[at + 1] << 8)); }
  uint32_t u32(size_t at) const {
    return static_cast<uint32_t>(data_[at]) | (static_cast<uint32_t>(data_[at + 1]) << 8) |
           (static_cast<uint32_t>(data_[at + 2]) << 16) |
           (static_cast<uint32_t>(data_[at + 3]) << 24);
  }
  uint64_t u64(size_t at) const {
    return static_cast<uint64_t>(u32(at)) | (static_cast<uint64_t>(u32(at + 4)) << 32);
  }
  int16_t i16(size_t at) const { return static_cast<int16_t>(u16(at)); }
  int32_t i32(size_t at) const { return static_cast<int32_t>(u32(at)); }
  int64_t i64(size_t at) const { return static_cast<int64_t>(u64(at)); }
  float f32(size_t at) const {
    const uint32_t bits = u32(at);
    float value;
    std::memcpy(&value, &bits, sizeof(value));
    return value;
  }
  // A fixed-size, zero-padded text field.
  std::string text(size_t at, size_t count) const;

 private:
  std::vector<uint8_t> data_;
  std::string file_;
};

// One frame's byte range [packages_begin, end) after its 24-byte header.
struct FrameSpan {
  int64_t frame_index = 0;
  size_t packages_begin = 0;
  size_t end = 0;
};

// Walks frame headers from `first_frame_offset` by their current/next offsets.
// current_offset must name the header's own position, next_offset must advance
// past the header and stay inside the file.
std::vector<FrameSpan> walk_frames(const Bytes& bytes, size_t first_frame_offset);

inline LidarPoint cartesian_point(double x_mm, double y_mm, double z_mm, uint8_t reflectivity) {
  return {static_cast<float>(x_mm * 1e-3), static_cast<float>(y_mm * 1e-3),
          static_cast<float>(z_mm * 1e-3), reflectivity};
}

// Livox spherical: theta is the zenith angle from +z, phi the azimuth from +x, both 0.01°.
LidarPoint spherical_point(uint32_t depth_mm, uint16_t theta_cdeg, uint16_t phi_cdeg,
                           uint8_t reflectivity);

// Applies `device.extrinsic` to points [first, end) of `frame` when it is enabled.
void apply_device_extrinsic(const LidarDeviceInfo& device, std::vector<LidarPoint>& points,
                            size_t first);

// The LVX2 part of read_lvx, after the public header has been checked.
LidarRecording read_lvx2(const Bytes& bytes);

// Version, frame duration and device count from the public and private
// headers, with the device blocks of `device_bytes` each checked to fit.
// Returns the offset of the first device block.
inline size_t read_headers(const Bytes& b, LidarRecording& rec, size_t device_bytes,
                           size_t* device_count) {
  rec.version_major = b.u8(16);
  rec.version_minor = b.u8(17);
  b.require(kPublicHeaderBytes, kPrivateHeaderBytes, "private header");
  rec.frame_duration_ms = b.u32(kPublicHeaderBytes);
  *device_count = b.u8(kPublicHeaderBytes + 4);
  const size_t at = kPublicHeaderBytes + kPrivateHeaderBytes;
  b.require(at, *device_count * device_bytes, std::to_string(*device_count) + " device info blocks");
  return at;
}

// The enable byte at `at`, then roll, pitch, yaw (degrees) and x, y, z (metres) as floats.
inline LidarExtrinsic read_extrinsic(const Bytes& b, size_t at) {
  LidarExtrinsic e;
  e.enabled = b.u8(at) != 0;
  e.roll_deg = b.f32(at + 1);
  e.pitch_deg = b.f32(at + 5);
  e.yaw_deg = b.f32(at + 9);
  e.x_m = b.f32(at + 13);
  e.y_m = b.f32(at + 17);
  e.z_m = b.f32(at + 21);
  return e;
}

}  // namespace fbd::io::lvx_detail
