// LVX v1.x and LVX2: our writer read back, files laid out by hand the way the
// Livox Viewer / SDK write them, and every malformed-input check.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "../support/temp_dir.h"
#include "fbd/core/error.h"
#include "fbd/io/lvx.h"
#include "fbd/io/point_cloud.h"

namespace fbd::io {
namespace {
namespace fs = std::filesystem;

// Little-endian byte builder for hand-made files.
class ByteWriter {
 public:
  void u8(uint8_t v) { bytes_.push_back(static_cast<char>(v)); }
  void u16(uint16_t v) { put(v, 2); }
  void u32(uint32_t v) { put(v, 4); }
  void i32(int32_t v) { put(static_cast<uint32_t>(v), 4); }
  void i16(int16_t v) { put(static_cast<uint16_t>(v), 2); }
  void u64(uint64_t v) { put(v, 8); }
  void f32(float v) {
    uint32_t bits;
    std::memcpy(&bits, &v, 4);
    u32(bits);
  }
  void text(const std::string& s, size_t n) {
    std::string field = s;
    field.resize(n, '\0');
    bytes_ += field;
  }
  void zeros(size_t n) { bytes_.append(n, '\0'); }
  size_t size() const { return bytes_.size(); }
  void patch_u64(size_t at, uint64_t v) {
    for (int i = 0; i < 8; ++i) bytes_[at + i] = static_cast<char>(v >> (8 * i));
  }
  std::string& bytes() { return bytes_; }

  // A frame header whose offsets are filled in by end_frame().
  void begin_frame() {
    frame_at_ = size();
    zeros(24);
  }
  void end_frame(uint64_t index) {
    patch_u64(frame_at_, frame_at_);
    patch_u64(frame_at_ + 8, size());
    patch_u64(frame_at_ + 16, index);
  }

  void public_header(uint8_t major, uint8_t minor) {
    text("livox_tech", 16);
    u8(major);
    u8(minor);
    u8(0);
    u8(0);
    u32(0xAC0EA767u);
  }

  void save(const fs::path& path) const {
    std::ofstream out(path, std::ios::binary);
    out.write(bytes_.data(), static_cast<std::streamsize>(bytes_.size()));
  }

 private:
  void put(uint64_t v, int n) {
    for (int i = 0; i < n; ++i) u8(static_cast<uint8_t>(v >> (8 * i)));
  }
  std::string bytes_;
  size_t frame_at_ = 0;
};

struct V1Device {
  std::string sn = "1PQDH5B00100041";
  uint8_t index = 0;
  uint8_t type = 1;
  bool extrinsic = false;
  float rpy_deg[3] = {0, 0, 0};
  float xyz_m[3] = {0, 0, 0};
};

void v1_headers(ByteWriter& w, uint8_t minor, const std::vector<V1Device>& devices) {
  w.public_header(1, minor);
  w.u32(50);
  w.u8(static_cast<uint8_t>(devices.size()));
  for (const V1Device& d : devices) {
    w.text(d.sn, 16);
    w.text("", 16);
    w.u8(d.index);
    w.u8(d.type);
    w.u8(d.extrinsic ? 1 : 0);
    for (float v : d.rpy_deg) w.f32(v);
    for (float v : d.xyz_m) w.f32(v);
  }
}

void v1_package_header(ByteWriter& w, uint8_t device_index, uint8_t data_type, uint64_t t_ns) {
  w.u8(device_index);
  w.u8(5);
  w.u8(0);
  w.u8(1);
  w.u8(0);
  w.u32(0);
  w.u8(0);
  w.u8(data_type);
  w.u64(t_ns);
}

// Expects read_lvx(path) to throw an input error naming the file and containing `reason`.
void expect_lvx_error(const fs::path& path, const std::string& reason) {
  try {
    read_lvx(path);
    FAIL() << "no error for " << path;
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kInput);
    EXPECT_NE(std::string(e.what()).find(path.filename().string()), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(reason), std::string::npos)
        << "message \"" << e.what() << "\" lacks \"" << reason << "\"";
  }
}

TEST(LvxRoundTrip, WriterOutputReadsBackWithinOneMillimetre) {
  const fbd::testing::TempDir tmp;
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> coord(-80.0f, 80.0f);
  std::vector<LidarFrame> frames(3);
  size_t real_points = 0;
  for (size_t f = 0; f < frames.size(); ++f) {
    frames[f].timestamp_ns = 1'000'000'000ull + f * 50'000'000ull;
    const size_t n = 150 + 60 * f;  // not a multiple of 96: exercises padding
    for (size_t i = 0; i < n; ++i) {
      LidarPoint p{coord(rng), coord(rng), coord(rng), static_cast<uint8_t>(rng() % 256)};
      if (i % 17 == 0) p = LidarPoint{};  // no-return
      real_points += is_no_return(p) ? 0 : 1;
      frames[f].points.push_back(p);
    }
  }
  LidarDeviceInfo device;
  device.lidar_sn = "3GGDJ6K00100101";
  const fs::path path = tmp / "round_trip.lvx";
  write_lvx(path, device, frames);

  const LidarRecording rec = read_lvx(path);
  EXPECT_EQ(rec.version_major, 1);
  EXPECT_EQ(rec.version_minor, 1);
  EXPECT_EQ(rec.frame_duration_ms, 50u);
  ASSERT_EQ(rec.devices.size(), 1u);
  EXPECT_EQ(rec.devices[0].lidar_sn, device.lidar_sn);
  EXPECT_EQ(rec.devices[0].device_type, static_cast<uint8_t>(LivoxDeviceType::kMid70));
  ASSERT_EQ(rec.frames.size(), frames.size());
  for (size_t f = 0; f < frames.size(); ++f) {
    const LidarFrame& got = rec.frames[f];
    EXPECT_EQ(got.frame_index, static_cast<int64_t>(f));
    EXPECT_EQ(got.timestamp_ns, frames[f].timestamp_ns);
    const size_t packages = (frames[f].points.size() + 95) / 96;
    ASSERT_EQ(got.points.size(), packages * 96);
    for (size_t i = 0; i < got.points.size(); ++i) {
      const LidarPoint want = i < frames[f].points.size() ? frames[f].points[i] : LidarPoint{};
      EXPECT_NEAR(got.points[i].x_m, want.x_m, 0.0005 + 1e-5);
      EXPECT_NEAR(got.points[i].y_m, want.y_m, 0.0005 + 1e-5);
      EXPECT_NEAR(got.points[i].z_m, want.z_m, 0.0005 + 1e-5);
      EXPECT_EQ(got.points[i].reflectivity, want.reflectivity);
    }
  }

  // Package timestamps advance by 96 points at 100 000 points/s = 960 µs.
  std::ifstream in(path, std::ios::binary);
  std::vector<char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const size_t first_package = 24 + 5 + 59 + 24;
  const size_t package_bytes = 19 + 96 * 14;
  auto stamp_at = [&](size_t package_at) {
    uint64_t t;
    std::memcpy(&t, bytes.data() + package_at + 11, 8);
    return t;
  };
  EXPECT_EQ(static_cast<uint8_t>(bytes[first_package + 10]), 2);  // extended Cartesian
  EXPECT_EQ(stamp_at(first_package), frames[0].timestamp_ns);
  EXPECT_EQ(stamp_at(first_package + package_bytes), frames[0].timestamp_ns + 960'000u);

  const PointCloud cloud = read_point_cloud(path);
  EXPECT_EQ(cloud.points.size(), real_points);
  EXPECT_EQ(cloud.dropped_no_return, rec.point_count() - real_points);
  EXPECT_EQ(cloud.format, "lvx1.1");
}

TEST(LvxHandBuilt, V10Mid40CartesianSphericalImuAndUnknownPackages) {
  const fbd::testing::TempDir tmp;
  ByteWriter w;
  v1_headers(w, 0, {V1Device{}});
  // Frame 0: Cartesian (type 0), an IMU package, spherical (type 1).
  w.begin_frame();
  v1_package_header(w, 0, 0, 5000);
  for (int i = 0; i < 100; ++i) {
    w.i32(i == 50 ? 0 : 1000 + i);  // point 50 is a no-return
    w.i32(i == 50 ? 0 : -2000 - i);
    w.i32(i == 50 ? 0 : 300);
    w.u8(static_cast<uint8_t>(i));
  }
  v1_package_header(w, 0, 6, 5100);
  for (int i = 0; i < 6; ++i) w.f32(0.5f);
  v1_package_header(w, 0, 1, 6000);
  for (int i = 0; i < 100; ++i) {
    // Cycle through directions whose Cartesian form is known exactly.
    const uint16_t theta[4] = {9000, 9000, 0, 4500};
    const uint16_t phi[4] = {0, 9000, 0, 18000};
    w.u32(i == 99 ? 0 : 4000);
    w.u16(theta[i % 4]);
    w.u16(phi[i % 4]);
    w.u8(200);
  }
  w.end_frame(0);
  // Frame 1: one Cartesian package, then a package type this reader does not
  // know followed by bytes that would be garbage as points.
  w.begin_frame();
  v1_package_header(w, 0, 0, 55000);
  for (int i = 0; i < 100; ++i) {
    w.i32(7000);
    w.i32(0);
    w.i32(-1500);
    w.u8(9);
  }
  v1_package_header(w, 0, 42, 56000);
  w.zeros(37);
  w.end_frame(1);
  const fs::path path = tmp / "mid40_v10.lvx";
  w.save(path);

  const LidarRecording rec = read_lvx(path);
  EXPECT_EQ(rec.version_minor, 0);
  ASSERT_EQ(rec.devices.size(), 1u);
  EXPECT_EQ(rec.devices[0].device_type, static_cast<uint8_t>(LivoxDeviceType::kMid40));
  EXPECT_EQ(rec.devices[0].lidar_sn, "1PQDH5B00100041");
  EXPECT_EQ(rec.imu_packages, 1u);
  EXPECT_EQ(rec.unknown_packages, 1u);
  ASSERT_EQ(rec.frames.size(), 2u);
  EXPECT_EQ(rec.frames[0].timestamp_ns, 5000u);
  EXPECT_EQ(rec.frames[1].timestamp_ns, 55000u);
  ASSERT_EQ(rec.frames[0].points.size(), 200u);
  ASSERT_EQ(rec.frames[1].points.size(), 100u);

  const LidarPoint& c = rec.frames[0].points[10];
  EXPECT_FLOAT_EQ(c.x_m, 1.010f);
  EXPECT_FLOAT_EQ(c.y_m, -2.010f);
  EXPECT_FLOAT_EQ(c.z_m, 0.300f);
  EXPECT_EQ(c.reflectivity, 10);

  const auto& s = rec.frames[0].points;
  const float h = 4.0f * std::sqrt(0.5f);
  EXPECT_NEAR(s[100].x_m, 4.0, 1e-5);  // theta 90°, phi 0: straight ahead
  EXPECT_NEAR(s[100].y_m, 0.0, 1e-5);
  EXPECT_NEAR(s[101].y_m, 4.0, 1e-5);  // phi 90°: to the left
  EXPECT_NEAR(s[101].x_m, 0.0, 1e-5);
  EXPECT_NEAR(s[102].z_m, 4.0, 1e-5);  // theta 0: up
  EXPECT_NEAR(s[103].x_m, -h, 1e-5);   // theta 45°, phi 180°
  EXPECT_NEAR(s[103].z_m, h, 1e-5);
  EXPECT_EQ(s[103].reflectivity, 200);
  EXPECT_TRUE(is_no_return(s[199]));  // depth 0

  const PointCloud cloud = merge_frames(rec);
  EXPECT_EQ(cloud.points.size(), 298u);  // two no-returns dropped
  EXPECT_EQ(cloud.dropped_no_return, 2u);
  EXPECT_EQ(cloud.format, "lvx1.0");
}

TEST(LvxHandBuilt, ExtendedDualAndTripleReturnTypes) {
  const fbd::testing::TempDir tmp;
  ByteWriter w;
  V1Device horizon;
  horizon.type = 3;
  v1_headers(w, 1, {horizon});
  w.begin_frame();
  v1_package_header(w, 0, 2, 1);  // extended Cartesian
  for (int i = 0; i < 96; ++i) {
    w.i32(100);
    w.i32(200);
    w.i32(300);
    w.u8(1);
    w.u8(0);
  }
  v1_package_header(w, 0, 3, 2);  // extended spherical
  for (int i = 0; i < 96; ++i) {
    w.u32(2000);
    w.u16(9000);
    w.u16(27000);  // phi 270°: to the right
    w.u8(2);
    w.u8(0);
  }
  v1_package_header(w, 0, 4, 3);  // dual Cartesian
  for (int i = 0; i < 48; ++i) {
    for (int e = 1; e <= 2; ++e) {
      w.i32(1000 * e);
      w.i32(0);
      w.i32(0);
      w.u8(static_cast<uint8_t>(10 * e));
      w.u8(0);
    }
  }
  v1_package_header(w, 0, 5, 4);  // dual spherical: one direction, two depths
  for (int i = 0; i < 48; ++i) {
    w.u16(0);
    w.u16(0);
    for (int e = 1; e <= 2; ++e) {
      w.u32(500 * e);
      w.u8(static_cast<uint8_t>(20 * e));
      w.u8(0);
    }
  }
  v1_package_header(w, 0, 7, 5);  // triple Cartesian
  for (int i = 0; i < 30; ++i) {
    for (int e = 1; e <= 3; ++e) {
      w.i32(0);
      w.i32(1000 * e);
      w.i32(0);
      w.u8(static_cast<uint8_t>(30 + e));
      w.u8(0);
    }
  }
  v1_package_header(w, 0, 8, 6);  // triple spherical
  for (int i = 0; i < 30; ++i) {
    w.u16(9000);
    w.u16(0);
    for (int e = 1; e <= 3; ++e) {
      w.u32(3000 * e);
      w.u8(static_cast<uint8_t>(40 + e));
      w.u8(0);
    }
  }
  w.end_frame(0);
  const fs::path path = tmp / "types.lvx";
  w.save(path);

  const LidarRecording rec = read_lvx(path);
  ASSERT_EQ(rec.frames.size(), 1u);
  const auto& p = rec.frames[0].points;
  ASSERT_EQ(p.size(), 96u + 96u + 96u + 96u + 90u + 90u);
  EXPECT_FLOAT_EQ(p[0].z_m, 0.3f);
  EXPECT_NEAR(p[96].y_m, -2.0, 1e-5);
  EXPECT_NEAR(p[96].x_m, 0.0, 1e-5);
  EXPECT_FLOAT_EQ(p[192].x_m, 1.0f);  // dual: first echo
  EXPECT_FLOAT_EQ(p[193].x_m, 2.0f);  // second echo
  EXPECT_EQ(p[193].reflectivity, 20);
  EXPECT_NEAR(p[288].z_m, 0.5, 1e-6);  // dual spherical, theta 0
  EXPECT_NEAR(p[289].z_m, 1.0, 1e-6);
  EXPECT_EQ(p[289].reflectivity, 40);
  EXPECT_FLOAT_EQ(p[386].y_m, 3.0f);  // triple: third echo
  EXPECT_EQ(p[386].reflectivity, 33);
  EXPECT_NEAR(p[476].x_m, 9.0, 1e-5);  // triple spherical, third echo
  EXPECT_EQ(p[476].reflectivity, 43);
}

TEST(LvxHandBuilt, ExtrinsicAppliedOnlyToDevicesThatEnableIt) {
  const fbd::testing::TempDir tmp;
  ByteWriter w;
  V1Device moved;
  moved.sn = "moved";
  moved.index = 0;
  moved.extrinsic = true;
  moved.rpy_deg[2] = 90.0f;  // yaw left by 90°
  moved.xyz_m[0] = 1.0f;
  moved.xyz_m[2] = -0.5f;
  V1Device fixed;
  fixed.sn = "fixed";
  fixed.index = 1;
  fixed.rpy_deg[2] = 90.0f;  // present but not enabled
  v1_headers(w, 1, {moved, fixed});
  w.begin_frame();
  for (uint8_t device : {0, 1}) {
    v1_package_header(w, device, 0, 0);
    for (int i = 0; i < 100; ++i) {
      w.i32(i == 0 ? 0 : 2000);
      w.i32(0);
      w.i32(i == 0 ? 0 : 1000);
      w.u8(5);
    }
  }
  w.end_frame(0);
  const fs::path path = tmp / "extrinsic.lvx";
  w.save(path);

  const LidarRecording rec = read_lvx(path);
  const auto& p = rec.frames.at(0).points;
  ASSERT_EQ(p.size(), 200u);
  // (2, 0, 1) turned 90° about z is (0, 2, 1), then shifted by (1, 0, -0.5).
  EXPECT_NEAR(p[1].x_m, 1.0, 1e-5);
  EXPECT_NEAR(p[1].y_m, 2.0, 1e-5);
  EXPECT_NEAR(p[1].z_m, 0.5, 1e-5);
  EXPECT_TRUE(is_no_return(p[0]));  // no-returns stay no-returns
  EXPECT_FLOAT_EQ(p[101].x_m, 2.0f);
  EXPECT_FLOAT_EQ(p[101].z_m, 1.0f);
}

TEST(LvxExtrinsic, RollPitchYawFollowLivoxOrder) {
  LidarExtrinsic roll{true, 90, 0, 0, 0, 0, 0};
  const LidarPoint r = apply_extrinsic(roll, {0, 1, 0, 0});  // y turns into z
  EXPECT_NEAR(r.z_m, 1.0, 1e-6);
  EXPECT_NEAR(r.y_m, 0.0, 1e-6);
  LidarExtrinsic pitch{true, 0, 90, 0, 0, 0, 0};
  const LidarPoint p = apply_extrinsic(pitch, {1, 0, 0, 0});  // x turns into -z
  EXPECT_NEAR(p.z_m, -1.0, 1e-6);
  // Yaw applied after roll: roll 90 then yaw 90 takes y to z (roll) and keeps it there;
  // x goes to y under the yaw.
  LidarExtrinsic both{true, 90, 0, 90, 0, 0, 0};
  const LidarPoint b1 = apply_extrinsic(both, {0, 1, 0, 0});
  const LidarPoint b2 = apply_extrinsic(both, {1, 0, 0, 0});
  EXPECT_NEAR(b1.z_m, 1.0, 1e-6);
  EXPECT_NEAR(b2.y_m, 1.0, 1e-6);
}

// A small valid v1.1 file: one device, one frame, one type-2 package.
ByteWriter small_v11() {
  ByteWriter w;
  V1Device mid70;
  mid70.type = 6;
  v1_headers(w, 1, {mid70});
  w.begin_frame();
  v1_package_header(w, 0, 2, 0);
  for (int i = 0; i < 96; ++i) {
    w.i32(5000);
    w.i32(0);
    w.i32(0);
    w.u8(50);
    w.u8(0);
  }
  w.end_frame(0);
  return w;
}

TEST(LvxBadInput, EachDefectNamesTheFileAndTheReason) {
  const fbd::testing::TempDir tmp;
  const fs::path dir = tmp.path();
  const size_t frame_at = 24 + 5 + 59;
  {
    ByteWriter w = small_v11();
    w.save(dir / "valid.lvx");
    EXPECT_EQ(read_lvx(dir / "valid.lvx").point_count(), 96u);
  }
  {
    ByteWriter w = small_v11();
    w.bytes()[3] = 'X';
    w.save(dir / "bad_signature.lvx");
    expect_lvx_error(dir / "bad_signature.lvx", "bad signature");
  }
  {
    ByteWriter w = small_v11();
    w.bytes()[21] = 0x55;
    w.save(dir / "bad_magic.lvx");
    expect_lvx_error(dir / "bad_magic.lvx", "bad magic");
  }
  {
    ByteWriter w = small_v11();
    w.bytes()[16] = 3;
    w.save(dir / "bad_version.lvx");
    expect_lvx_error(dir / "bad_version.lvx", "unsupported LVX version 3");
  }
  {
    ByteWriter w = small_v11();
    w.bytes().resize(20);
    w.save(dir / "short_header.lvx");
    expect_lvx_error(dir / "short_header.lvx", "public header");
  }
  {
    ByteWriter w = small_v11();
    w.bytes()[24 + 4] = 9;  // nine devices claimed, one present
    w.bytes().resize(frame_at + 100);
    w.save(dir / "device_count.lvx");
    expect_lvx_error(dir / "device_count.lvx", "9 device info blocks");
  }
  {
    ByteWriter w = small_v11();
    w.bytes().resize(w.size() - 500);  // recording cut off mid-frame
    w.save(dir / "truncated_frame.lvx");
    expect_lvx_error(dir / "truncated_frame.lvx", "past the end of the file");
  }
  {
    ByteWriter w = small_v11();
    w.bytes().resize(w.size() + 10);  // a partial frame header after the last frame
    w.save(dir / "partial_header.lvx");
    expect_lvx_error(dir / "partial_header.lvx", "frame header 1");
  }
  {
    ByteWriter w = small_v11();
    w.patch_u64(frame_at + 8, frame_at + 4);  // next_offset pointing backwards
    w.save(dir / "backwards.lvx");
    expect_lvx_error(dir / "backwards.lvx", "does not advance");
  }
  {
    ByteWriter w = small_v11();
    w.patch_u64(frame_at, 12345);
    w.save(dir / "current_offset.lvx");
    expect_lvx_error(dir / "current_offset.lvx", "current_offset 12345");
  }
  {
    ByteWriter w = small_v11();
    w.patch_u64(frame_at + 8, frame_at + 24 + 19 + 500);  // frame shorter than its package
    w.bytes().resize(frame_at + 24 + 19 + 500);
    w.save(dir / "package_overrun.lvx");
    expect_lvx_error(dir / "package_overrun.lvx", "96 points of data type 2 do not fit");
  }
  {
    ByteWriter w = small_v11();
    w.bytes()[frame_at + 24] = 4;  // device index 4 is not listed
    w.save(dir / "device_index.lvx");
    expect_lvx_error(dir / "device_index.lvx", "device index 4");
  }
  expect_lvx_error(dir / "missing.lvx", "cannot open");
}

void v2_headers(ByteWriter& w, uint32_t lidar_id, bool extrinsic) {
  w.public_header(2, 0);
  w.u32(50);
  w.u8(1);
  w.text("47MDL9T0020193", 16);
  w.text("", 16);
  w.u32(lidar_id);
  w.u8(8);  // lidar type
  w.u8(9);  // device type (Mid-360)
  w.u8(extrinsic ? 1 : 0);
  w.f32(0);
  w.f32(0);
  w.f32(extrinsic ? 180.0f : 0.0f);  // yaw
  w.f32(0);
  w.f32(0);
  w.f32(extrinsic ? 2.0f : 0.0f);  // z
}

void v2_package_header(ByteWriter& w, uint32_t lidar_id, uint8_t data_type, uint64_t t_ns,
                       uint32_t length) {
  w.u8(0);
  w.u32(lidar_id);
  w.u8(8);
  w.u8(0);
  w.u64(t_ns);
  w.u16(0);
  w.u8(data_type);
  w.u32(length);
  w.u8(0);
  w.zeros(4);
}

ByteWriter lvx2_file(bool extrinsic) {
  ByteWriter w;
  v2_headers(w, 0xC0A8010B, extrinsic);
  w.begin_frame();
  v2_package_header(w, 0xC0A8010B, 1, 777, 2 * 14);  // high-precision Cartesian
  for (int i = 0; i < 2; ++i) {
    w.i32(1500);
    w.i32(-250);
    w.i32(i == 0 ? 100 : 0);
    w.u8(60);
    w.u8(0);
  }
  v2_package_header(w, 0xC0A8010B, 0, 778, 24);  // IMU
  w.zeros(24);
  v2_package_header(w, 0xC0A8010B, 77, 779, 5);  // unknown, stepped over by its length
  w.zeros(5);
  v2_package_header(w, 0xC0A8010B, 2, 780, 8);  // low precision, cm
  w.i16(123);
  w.i16(-45);
  w.i16(6);
  w.u8(70);
  w.u8(0);
  v2_package_header(w, 0xC0A8010B, 3, 781, 10);  // spherical
  w.u32(2500);
  w.u16(9000);
  w.u16(9000);
  w.u8(80);
  w.u8(0);
  w.end_frame(0);
  w.begin_frame();
  w.end_frame(1);  // an empty frame is legal
  return w;
}

TEST(Lvx2, ReadsAllPointTypesAndStepsOverUnknownPackages) {
  const fbd::testing::TempDir tmp;
  const fs::path path = tmp / "viewer2.lvx2";
  lvx2_file(false).save(path);
  const LidarRecording rec = read_lvx(path);
  EXPECT_EQ(rec.version_major, 2);
  ASSERT_EQ(rec.devices.size(), 1u);
  EXPECT_EQ(rec.devices[0].lidar_id, 0xC0A8010Bu);
  EXPECT_EQ(rec.devices[0].device_type, 9);
  EXPECT_EQ(rec.imu_packages, 1u);
  EXPECT_EQ(rec.unknown_packages, 1u);
  ASSERT_EQ(rec.frames.size(), 2u);
  EXPECT_EQ(rec.frames[0].timestamp_ns, 777u);
  EXPECT_TRUE(rec.frames[1].points.empty());
  const auto& p = rec.frames[0].points;
  ASSERT_EQ(p.size(), 4u);
  EXPECT_FLOAT_EQ(p[0].x_m, 1.5f);
  EXPECT_FLOAT_EQ(p[0].y_m, -0.25f);
  EXPECT_FLOAT_EQ(p[2].x_m, 1.23f);
  EXPECT_FLOAT_EQ(p[2].y_m, -0.45f);
  EXPECT_EQ(p[2].reflectivity, 70);
  EXPECT_NEAR(p[3].y_m, 2.5, 1e-5);
  EXPECT_NEAR(p[3].x_m, 0.0, 1e-5);
  const PointCloud cloud = read_point_cloud(path);
  EXPECT_EQ(cloud.points.size(), 4u);
  EXPECT_EQ(cloud.format, "lvx2");
}

TEST(Lvx2, ExtrinsicIsApplied) {
  const fbd::testing::TempDir tmp;
  const fs::path path = tmp / "viewer2_extrinsic.lvx2";
  lvx2_file(true).save(path);
  const LidarRecording rec = read_lvx(path);
  const auto& p = rec.frames.at(0).points;
  ASSERT_EQ(p.size(), 4u);
  EXPECT_NEAR(p[0].x_m, -1.5, 1e-5);  // yaw 180° flips x and y, then z + 2
  EXPECT_NEAR(p[0].y_m, 0.25, 1e-5);
  EXPECT_NEAR(p[0].z_m, 2.1, 1e-5);
}

TEST(Lvx2, BadPackagesNameFileAndReason) {
  const fbd::testing::TempDir tmp;
  const fs::path dir = tmp.path();
  const size_t package_at = 24 + 5 + 63 + 24;
  {
    ByteWriter w = lvx2_file(false);
    w.bytes()[package_at + 18] = static_cast<char>(0xF0);  // length far beyond the frame
    w.save(dir / "v2_length.lvx2");
    expect_lvx_error(dir / "v2_length.lvx2", "does not fit before the next frame");
  }
  {
    ByteWriter w = lvx2_file(false);
    w.bytes()[package_at + 18] = 27;  // not a multiple of 14; the rest misparses but is bounded
    w.save(dir / "v2_multiple.lvx2");
    expect_lvx_error(dir / "v2_multiple.lvx2", "whole number of 14-byte points");
  }
  {
    ByteWriter w = lvx2_file(false);
    w.bytes()[package_at + 1] = 1;  // lidar id not in the device list
    w.save(dir / "v2_lidar_id.lvx2");
    expect_lvx_error(dir / "v2_lidar_id.lvx2", "lidar id");
  }
  {
    ByteWriter w = lvx2_file(false);
    w.bytes().resize(w.size() - 30);
    w.save(dir / "v2_truncated.lvx2");
    expect_lvx_error(dir / "v2_truncated.lvx2", "past the end of the file");
  }
}

}  // namespace
}  // namespace fbd::io

namespace fbd::io {
namespace {

// Damaged files from the field: whatever the damage, the reader either reads
// the file or throws fbd::Error; it never reads outside the buffer or crashes.
TEST(LvxBadInput, RandomCorruptionAndTruncationNeverEscapeAsCrashes) {
  const fbd::testing::TempDir tmp;
  std::vector<LidarFrame> frames(2);
  for (auto& f : frames) f.points.assign(150, LidarPoint{1.0f, 2.0f, 3.0f, 4});
  write_lvx(tmp / "clean.lvx", LidarDeviceInfo{}, frames);
  std::ifstream in(tmp / "clean.lvx", std::ios::binary);
  const std::string clean((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string v2 = lvx2_file(true).bytes();

  std::mt19937 rng(11);
  int errors = 0, reads = 0;
  for (int trial = 0; trial < 400; ++trial) {
    std::string bytes = trial % 2 ? clean : v2;
    const int flips = 1 + static_cast<int>(rng() % 4);
    for (int k = 0; k < flips; ++k) {
      // Mostly headers, where damage changes the structure.
      const size_t at = rng() % std::min<size_t>(bytes.size(), 160);
      bytes[at] = static_cast<char>(rng());
    }
    if (trial % 3 == 0) bytes.resize(rng() % bytes.size());
    const fs::path path = tmp / ("damaged_" + std::to_string(trial) + ".lvx");
    {
      std::ofstream out(path, std::ios::binary);
      out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    }
    try {
      read_lvx(path);
      ++reads;
    } catch (const Error& e) {
      EXPECT_EQ(e.kind(), ErrorKind::kInput);
      ++errors;
    }
  }
  EXPECT_GT(errors, 100);  // most damage is caught...
  EXPECT_GT(reads, 10);    // ...while damage to plain values (floats, points) reads fine
}

}  // namespace
}  // namespace fbd::io
