#include "fbd/io/lvx.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iterator>
#include <limits>
#include <sstream>

#include "fbd/core/atomic_file.h"
#include "fbd/core/error.h"
#include "fbd/core/log.h"
#include "fbd/core/math_constants.h"
#include "fbd/io/lvx_internal.h"

namespace fbd::io {
namespace fs = std::filesystem;

namespace lvx_detail {

void Bytes::require(size_t offset, size_t count, const std::string& what) const {
  if (offset > data_.size() || count > data_.size() - offset) {
    std::ostringstream reason;
    reason << "truncated: " << what << " needs bytes " << offset << ".." << offset + count
           << " but the file has " << data_.size();
    fail(reason.str());
  }
}

void Bytes::fail(const std::string& reason) const {
  throw_input_error(file_, reason);
}

std::string Bytes::text(size_t at, size_t count) const {
  std::string out(reinterpret_cast<const char*>(data_.data() + at), count);
  out.resize(std::strlen(out.c_str()));
  return out;
}

std::vector<FrameSpan> walk_frames(const Bytes& bytes, size_t first_frame_offset) {
  std::vector<FrameSpan> frames;
  size_t offset = first_frame_offset;
  while (offset < bytes.size()) {
    bytes.require(offset, kFrameHeaderBytes, "frame header " + std::to_string(frames.size()));
    const int64_t current = bytes.i64(offset);
    const int64_t next = bytes.i64(offset + 8);
    std::ostringstream where;
    where << "frame " << frames.size() << " at byte " << offset;
    if (current != static_cast<int64_t>(offset)) {
      bytes.fail(where.str() + ": current_offset " + std::to_string(current) +
                 " does not match its position");
    }
    if (next < static_cast<int64_t>(offset + kFrameHeaderBytes)) {
      bytes.fail(where.str() + ": next_offset " + std::to_string(next) +
                 " does not advance past the frame header");
    }
    if (static_cast<uint64_t>(next) > bytes.size()) {
      bytes.fail(where.str() + ": next_offset " + std::to_string(next) +
                 " lies past the end of the file (" + std::to_string(bytes.size()) +
                 " bytes); truncated frame");
    }
    frames.push_back(
        {bytes.i64(offset + 16), offset + kFrameHeaderBytes, static_cast<size_t>(next)});
    offset = static_cast<size_t>(next);
  }
  return frames;
}

LidarPoint spherical_point(uint32_t depth_mm, uint16_t theta_cdeg, uint16_t phi_cdeg,
                           uint8_t reflectivity) {
  constexpr double kRadPerCdeg = kPi / 18000.0;
  const double theta = theta_cdeg * kRadPerCdeg;
  const double phi = phi_cdeg * kRadPerCdeg;
  const double r = static_cast<double>(depth_mm);
  return cartesian_point(r * std::sin(theta) * std::cos(phi), r * std::sin(theta) * std::sin(phi),
                         r * std::cos(theta), reflectivity);
}

void apply_device_extrinsic(const LidarDeviceInfo& device, std::vector<LidarPoint>& points,
                            size_t first) {
  if (!device.extrinsic.enabled) return;
  for (size_t i = first; i < points.size(); ++i) {
    points[i] = apply_extrinsic(device.extrinsic, points[i]);
  }
}

}  // namespace lvx_detail

namespace {
using lvx_detail::Bytes;
using lvx_detail::kFrameHeaderBytes;
using lvx_detail::kMagicCode;
using lvx_detail::kPrivateHeaderBytes;
using lvx_detail::kPublicHeaderBytes;

constexpr size_t kV1DeviceInfoBytes = 59;
constexpr size_t kV1PackageHeaderBytes = 19;
constexpr uint8_t kV1ImuDataType = 6;

// How a v1 point data type lays out its package: `returns` echoes share one
// direction in the spherical multi-return types.
struct V1PointLayout {
  int points_per_package;
  int bytes_per_point;
  int returns;
  bool spherical;
  bool has_tag;
};

bool v1_layout(uint8_t data_type, V1PointLayout* layout) {
  switch (data_type) {
    case 0:
      *layout = {100, 13, 1, false, false};
      return true;
    case 1:
      *layout = {100, 9, 1, true, false};
      return true;
    case 2:
      *layout = {96, 14, 1, false, true};
      return true;
    case 3:
      *layout = {96, 10, 1, true, true};
      return true;
    case 4:
      *layout = {48, 28, 2, false, true};
      return true;
    case 5:
      *layout = {48, 16, 2, true, true};
      return true;
    case 7:
      *layout = {30, 42, 3, false, true};
      return true;
    case 8:
      *layout = {30, 22, 3, true, true};
      return true;
    default:
      return false;
  }
}

void decode_v1_points(const Bytes& b, size_t at, const V1PointLayout& layout,
                      std::vector<LidarPoint>& out) {
  const int cartesian_echo_bytes = layout.has_tag ? 14 : 13;
  for (int i = 0; i < layout.points_per_package; ++i) {
    const size_t p = at + static_cast<size_t>(i) * layout.bytes_per_point;
    if (!layout.spherical) {
      for (int e = 0; e < layout.returns; ++e) {
        const size_t q = p + static_cast<size_t>(e) * cartesian_echo_bytes;
        out.push_back(
            lvx_detail::cartesian_point(b.i32(q), b.i32(q + 4), b.i32(q + 8), b.u8(q + 12)));
      }
    } else if (layout.returns == 1) {
      out.push_back(lvx_detail::spherical_point(b.u32(p), b.u16(p + 4), b.u16(p + 6), b.u8(p + 8)));
    } else {
      // Multi-return spherical: one direction, then (depth u32, reflectivity, tag) per echo.
      const uint16_t theta = b.u16(p);
      const uint16_t phi = b.u16(p + 2);
      for (int e = 0; e < layout.returns; ++e) {
        const size_t q = p + 4 + static_cast<size_t>(e) * 6;
        out.push_back(lvx_detail::spherical_point(b.u32(q), theta, phi, b.u8(q + 4)));
      }
    }
  }
}

LidarRecording read_lvx1(const Bytes& b) {
  LidarRecording rec;
  size_t device_count = 0;
  size_t at = lvx_detail::read_headers(b, rec, kV1DeviceInfoBytes, &device_count);
  for (size_t d = 0; d < device_count; ++d, at += kV1DeviceInfoBytes) {
    LidarDeviceInfo dev;
    dev.lidar_sn = b.text(at, 16);
    dev.hub_sn = b.text(at + 16, 16);
    dev.device_index = b.u8(at + 32);
    dev.device_type = b.u8(at + 33);
    dev.extrinsic = lvx_detail::read_extrinsic(b, at + 34);
    rec.devices.push_back(dev);
  }

  for (const lvx_detail::FrameSpan& span : lvx_detail::walk_frames(b, at)) {
    LidarFrame frame;
    frame.frame_index = span.frame_index;
    bool have_timestamp = false;
    size_t p = span.packages_begin;
    while (p < span.end) {
      const std::string where =
          "frame " + std::to_string(span.frame_index) + ", package at byte " + std::to_string(p);
      if (span.end - p < kV1PackageHeaderBytes) {
        b.fail(where + ": package header does not fit before the next frame");
      }
      const uint8_t device_index = b.u8(p);
      const uint8_t data_type = b.u8(p + 10);
      const uint64_t timestamp = b.u64(p + 11);
      const size_t data_begin = p + kV1PackageHeaderBytes;
      V1PointLayout layout{};
      if (!v1_layout(data_type, &layout)) {
        // No length field: an unknown package hides where the next one starts,
        // so the rest of this frame is skipped.
        if (data_type == kV1ImuDataType) {
          constexpr size_t kImuBytes = 24;
          if (span.end - data_begin < kImuBytes) b.fail(where + ": IMU package is truncated");
          ++rec.imu_packages;
          p = data_begin + kImuBytes;
          continue;
        }
        ++rec.unknown_packages;
        log::debug(b.file(), ": ", where, ": unknown data type ", int(data_type),
                   ", skipping to the next frame");
        break;
      }
      const size_t data_bytes =
          static_cast<size_t>(layout.points_per_package) * layout.bytes_per_point;
      if (span.end - data_begin < data_bytes) {
        b.fail(where + ": " + std::to_string(layout.points_per_package) + " points of data type " +
               std::to_string(data_type) + " do not fit before the next frame");
      }
      const auto device =
          std::find_if(rec.devices.begin(), rec.devices.end(),
                       [&](const LidarDeviceInfo& d) { return d.device_index == device_index; });
      if (device == rec.devices.end()) {
        b.fail(where + ": device index " + std::to_string(device_index) +
               " is not in the device list");
      }
      if (!have_timestamp) {
        frame.timestamp_ns = timestamp;
        have_timestamp = true;
      }
      const size_t first = frame.points.size();
      decode_v1_points(b, data_begin, layout, frame.points);
      lvx_detail::apply_device_extrinsic(*device, frame.points, first);
      p = data_begin + data_bytes;
    }
    rec.frames.push_back(std::move(frame));
  }
  return rec;
}

Bytes load_file(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw_input_error(path.string(), "cannot open file");
  std::vector<uint8_t> data((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) throw_input_error(path.string(), "read failed");
  return Bytes(std::move(data), path.string());
}

// Little-endian appends for the writer.
void put_u8(std::string& out, uint8_t v) {
  out.push_back(static_cast<char>(v));
}
void put_u32(std::string& out, uint32_t v) {
  for (int i = 0; i < 4; ++i) put_u8(out, static_cast<uint8_t>(v >> (8 * i)));
}
void put_u64(std::string& out, uint64_t v) {
  for (int i = 0; i < 8; ++i) put_u8(out, static_cast<uint8_t>(v >> (8 * i)));
}
void put_f32(std::string& out, float v) {
  uint32_t bits;
  std::memcpy(&bits, &v, sizeof(bits));
  put_u32(out, bits);
}
void put_text(std::string& out, const std::string& text, size_t count) {
  std::string field = text.substr(0, count - 1);  // keep a terminating zero
  field.resize(count, '\0');
  out += field;
}
void put_i64_at(std::string& out, size_t at, int64_t v) {
  for (int i = 0; i < 8; ++i) out[at + i] = static_cast<char>(static_cast<uint64_t>(v) >> (8 * i));
}

int32_t to_mm(float metres) {
  if (!std::isfinite(metres)) return 0;
  const double mm = std::round(static_cast<double>(metres) * 1000.0);
  return static_cast<int32_t>(std::clamp(mm, -2147483648.0, 2147483647.0));
}

}  // namespace

bool is_lvx_file(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  char head[11] = {};
  if (!in.read(head, sizeof(head))) return false;
  return std::memcmp(head, lvx_detail::kSignature, sizeof(head)) == 0;  // includes the zero byte
}

LidarRecording read_lvx(const fs::path& path) {
  const Bytes b = load_file(path);
  b.require(0, kPublicHeaderBytes, "public header");
  for (size_t i = 0; i < 16; ++i) {
    const char expected = i < 10 ? lvx_detail::kSignature[i] : '\0';
    if (static_cast<char>(b.u8(i)) != expected) b.fail("bad signature: not a Livox LVX file");
  }
  const uint32_t magic = b.u32(20);
  if (magic != kMagicCode) {
    std::ostringstream reason;
    reason << "bad magic code 0x" << std::hex << magic << " (expected 0x" << kMagicCode << ")";
    b.fail(reason.str());
  }
  const int major = b.u8(16);
  LidarRecording rec;
  if (major == 1) {
    rec = read_lvx1(b);
  } else if (major == 2) {
    rec = lvx_detail::read_lvx2(b);
  } else {
    b.fail("unsupported LVX version " + std::to_string(major) + "." + std::to_string(b.u8(17)));
  }
  log::debug(path.string(), ": LVX ", rec.version_major, ".", rec.version_minor, ", ",
             rec.devices.size(), " devices, ", rec.frames.size(), " frames, ", rec.point_count(),
             " points, ", rec.imu_packages, " IMU packages skipped");
  return rec;
}

void write_lvx(const fs::path& path, const LidarDeviceInfo& device,
               const std::vector<LidarFrame>& frames, const LvxWriteOptions& options) {
  if (options.point_rate_hz == 0) throw_input_error(path.string(), "point rate must be positive");
  constexpr int kPointsPerPackage = 96;
  constexpr uint8_t kExtendCartesian = 2;
  const uint64_t package_interval_ns =
      static_cast<uint64_t>(kPointsPerPackage) * 1000000000ull / options.point_rate_hz;

  std::string out;
  out.append(lvx_detail::kSignature, 10);
  out.append(6, '\0');
  for (uint8_t v : {1, 1, 0, 0}) put_u8(out, v);
  put_u32(out, kMagicCode);
  put_u32(out, options.frame_duration_ms);
  put_u8(out, 1);
  put_text(out, device.lidar_sn, 16);
  put_text(out, device.hub_sn, 16);
  put_u8(out, device.device_index);
  put_u8(out, device.device_type);
  put_u8(out, device.extrinsic.enabled ? 1 : 0);
  for (float v : {device.extrinsic.roll_deg, device.extrinsic.pitch_deg, device.extrinsic.yaw_deg,
                  device.extrinsic.x_m, device.extrinsic.y_m, device.extrinsic.z_m}) {
    put_f32(out, v);
  }

  for (size_t f = 0; f < frames.size(); ++f) {
    const LidarFrame& frame = frames[f];
    const size_t header_at = out.size();
    out.append(kFrameHeaderBytes, '\0');
    const size_t packages = (frame.points.size() + kPointsPerPackage - 1) / kPointsPerPackage;
    for (size_t k = 0; k < packages; ++k) {
      put_u8(out, device.device_index);
      put_u8(out, 5);   // packet protocol version
      put_u8(out, 0);   // slot
      put_u8(out, 1);   // lidar id
      put_u8(out, 0);   // reserved
      put_u32(out, 0);  // status code: all fine
      put_u8(out, 0);   // timestamp type: no sync, nanoseconds
      put_u8(out, kExtendCartesian);
      put_u64(out, frame.timestamp_ns + k * package_interval_ns);
      for (int i = 0; i < kPointsPerPackage; ++i) {
        const size_t idx = k * kPointsPerPackage + i;
        LidarPoint p;  // padding: no return
        if (idx < frame.points.size()) p = frame.points[idx];
        const bool finite = std::isfinite(p.x_m) && std::isfinite(p.y_m) && std::isfinite(p.z_m);
        put_u32(out, static_cast<uint32_t>(finite ? to_mm(p.x_m) : 0));
        put_u32(out, static_cast<uint32_t>(finite ? to_mm(p.y_m) : 0));
        put_u32(out, static_cast<uint32_t>(finite ? to_mm(p.z_m) : 0));
        put_u8(out, finite ? p.reflectivity : 0);
        put_u8(out, 0);  // tag: no noise flags
      }
    }
    put_i64_at(out, header_at, static_cast<int64_t>(header_at));
    put_i64_at(out, header_at + 8, static_cast<int64_t>(out.size()));
    put_i64_at(out, header_at + 16, static_cast<int64_t>(f));
  }

  write_file_atomic(path, out.data(), out.size());
}

}  // namespace fbd::io
