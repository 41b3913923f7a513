// PCD/PLY through PCL, CSV, and the format dispatch of read_point_cloud.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <string>

#include "../support/temp_dir.h"
#include "fbd/core/error.h"
#include "fbd/io/point_cloud.h"

namespace fbd::io {
namespace {
namespace fs = std::filesystem;

void write_file(const fs::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
}

void expect_input_error(const fs::path& path, const std::string& reason) {
  try {
    read_point_cloud(path);
    FAIL() << "no error for " << path;
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kInput);
    EXPECT_NE(std::string(e.what()).find(path.filename().string()), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(reason), std::string::npos)
        << "message \"" << e.what() << "\" lacks \"" << reason << "\"";
  }
}

PointCloud sample_cloud() {
  PointCloud cloud;
  for (int i = 0; i < 250; ++i) {
    cloud.points.push_back(
        {0.25f * i - 10.0f, std::sin(0.1f * i) * 3.0f, 0.01f * i + 0.5f, static_cast<uint8_t>(i)});
  }
  return cloud;
}

TEST(PointCloudPcd, PclBinaryWriterRoundTripIsExact) {
  const fbd::testing::TempDir tmp;
  const PointCloud cloud = sample_cloud();
  const fs::path path = tmp / "cloud.pcd";
  write_point_cloud(path, cloud);
  const PointCloud back = read_point_cloud(path);
  EXPECT_EQ(back.format, "pcd");
  ASSERT_EQ(back.points.size(), cloud.points.size());
  for (size_t i = 0; i < cloud.points.size(); ++i) {
    EXPECT_EQ(back.points[i].x_m, cloud.points[i].x_m);
    EXPECT_EQ(back.points[i].y_m, cloud.points[i].y_m);
    EXPECT_EQ(back.points[i].z_m, cloud.points[i].z_m);
    EXPECT_EQ(back.points[i].reflectivity, cloud.points[i].reflectivity);
  }
}

TEST(PointCloudPcd, AsciiFromAnotherToolWithTypedFieldsAndBadPoints) {
  const fbd::testing::TempDir tmp;
  // Field order and types differ from ours: reflectivity as uint8 before x.
  const fs::path path = tmp / "other_tool.dat";  // no extension: found by content
  write_file(path,
             "# .PCD v0.7 - Point Cloud Data file format\n"
             "VERSION 0.7\n"
             "FIELDS reflectivity x y z\n"
             "SIZE 1 4 4 8\n"
             "TYPE U F F F\n"
             "COUNT 1 1 1 1\n"
             "WIDTH 4\n"
             "HEIGHT 1\n"
             "VIEWPOINT 0 0 0 1 0 0 0\n"
             "POINTS 4\n"
             "DATA ascii\n"
             "17 1.5 -2.25 0.125\n"
             "0 0 0 0\n"
             "3 nan 1 1\n"
             "255 10 20 30\n");
  const PointCloud cloud = read_point_cloud(path);
  ASSERT_EQ(cloud.points.size(), 2u);
  EXPECT_EQ(cloud.dropped_no_return, 1u);
  EXPECT_EQ(cloud.dropped_non_finite, 1u);
  EXPECT_FLOAT_EQ(cloud.points[0].x_m, 1.5f);
  EXPECT_FLOAT_EQ(cloud.points[0].y_m, -2.25f);
  EXPECT_FLOAT_EQ(cloud.points[0].z_m, 0.125f);
  EXPECT_EQ(cloud.points[0].reflectivity, 17);
  EXPECT_EQ(cloud.points[1].reflectivity, 255);
}

TEST(PointCloudPcd, NoPointsOrNoCoordinatesIsAnError) {
  const fbd::testing::TempDir tmp;
  const fs::path dir = tmp.path();
  write_file(dir / "empty.pcd",
             "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n"
             "WIDTH 0\nHEIGHT 1\nPOINTS 0\nDATA ascii\n");
  expect_input_error(dir / "empty.pcd", "no points");
  write_file(dir / "no_xyz.pcd",
             "VERSION 0.7\nFIELDS a b\nSIZE 4 4\nTYPE F F\nCOUNT 1 1\n"
             "WIDTH 1\nHEIGHT 1\nPOINTS 1\nDATA ascii\n1 2\n");
  expect_input_error(dir / "no_xyz.pcd", "no x, y and z");
  write_file(dir / "garbage.pcd", "this is not a point cloud\n");
  expect_input_error(dir / "garbage.pcd", "PCD");
  // A binary PCD cut short: the header promises more bytes than follow.
  write_point_cloud(dir / "cut.pcd", sample_cloud());
  fs::resize_file(dir / "cut.pcd", fs::file_size(dir / "cut.pcd") - 100);
  expect_input_error(dir / "cut.pcd", "truncated");
}

// Found by fuzzing (tests/fuzz/fuzz_point_cloud.cc): PCL steps over header
// lines it does not know and then read our binary points from the wrong place
// (a SEGV inside PCDReader::read); only the header the format defines passes.
TEST(PointCloudPcd, HeaderLinesPclWouldMisreadAreInputErrors) {
  const fbd::testing::TempDir tmp;
  write_point_cloud(tmp / "good.pcd", sample_cloud());
  std::ifstream in(tmp / "good.pcd", std::ios::binary);
  const std::string good((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  ASSERT_EQ(read_point_cloud(tmp / "good.pcd").points.size(), 250u);
  auto with_line_before = [&](const std::string& key, const std::string& line) {
    std::string bytes = good;
    bytes.insert(bytes.find(key), line);
    return bytes;
  };
  write_file(tmp / "stray.pcd", with_line_before("VERSION", "1.0500,0.0000,0.2000,5\n"));
  expect_input_error(tmp / "stray.pcd", "PCD header: unknown line \"1.0500,0.0000,0.2000,5\"");
  write_file(tmp / "twice.pcd", with_line_before("DATA", "WIDTH 250\n"));
  expect_input_error(tmp / "twice.pcd", "PCD header: WIDTH given twice");
  write_file(tmp / "early.pcd", with_line_before("VERSION", "SIZE 4 4 4 4\n"));
  expect_input_error(tmp / "early.pcd", "PCD header: SIZE before FIELDS");
  // Also found by fuzzing: a COUNT past 64 bits saturated strtoull, the byte
  // count wrapped and PCL read past the data (SEGV in readBodyBinary).
  std::string huge = good;
  const size_t count = huge.find("COUNT 1 1 1 1");
  ASSERT_NE(count, std::string::npos);
  huge.replace(count, 13, "COUNT 1 1 1 " + std::string(54, '0').replace(0, 1, "1"));
  write_file(tmp / "count.pcd", huge);
  expect_input_error(tmp / "count.pcd", "PCD header: COUNT 100000000000000000000000 is too large");
  // And a FIELDS name with a byte that is not ASCII, on which PCL appended
  // about 100 TB to a string (found by fuzzing).
  std::string name = good;
  name.replace(name.find("intensity"), 9, "intensi\xBCty");
  write_file(tmp / "name.pcd", name);
  expect_input_error(tmp / "name.pcd", "PCD header: a byte that is not ASCII");
  // Point data that begins with a header keyword: PCL's reader goes on
  // reading header lines past DATA and asked for 100 TB (found by fuzzing).
  // A first line that only looks like a comment is harmless to PCL.
  const size_t data = good.find("DATA binary\n") + 12;
  ASSERT_GT(data, 12u);
  std::string keyword = good;
  keyword.replace(data, 6, "FIELDS");
  write_file(tmp / "keyword.pcd", keyword);
  expect_input_error(tmp / "keyword.pcd", "the point data begins like a FIELDS header line");
  std::string hash = good;
  hash.replace(data, 1, "#");
  write_file(tmp / "hash.pcd", hash);
  EXPECT_EQ(read_point_cloud(tmp / "hash.pcd").points.size(), 250u);
}

TEST(PointCloudPly, TruncatedOrEmptyPlyIsAnInputError) {
  const fbd::testing::TempDir tmp;
  write_file(tmp / "short.ply",
             "ply\nformat ascii 1.0\nelement vertex 5\nproperty float x\nproperty float y\n"
             "property float z\nend_header\n1 2 3\n");
  EXPECT_THROW(read_point_cloud(tmp / "short.ply"), Error);
  write_file(tmp / "empty.ply",
             "ply\nformat ascii 1.0\nelement vertex 0\nproperty float x\nproperty float y\n"
             "property float z\nend_header\n");
  expect_input_error(tmp / "empty.ply", "empty.ply");
  write_file(tmp / "noise.ply", "ply\nthis is not a header\n");
  expect_input_error(tmp / "noise.ply", "PLY");
}

TEST(PointCloudPly, PclWriterRoundTrip) {
  const fbd::testing::TempDir tmp;
  const PointCloud cloud = sample_cloud();
  const fs::path path = tmp / "cloud.ply";
  write_point_cloud(path, cloud);
  const PointCloud back = read_point_cloud(path);
  EXPECT_EQ(back.format, "ply");
  ASSERT_EQ(back.points.size(), cloud.points.size());
  for (size_t i = 0; i < cloud.points.size(); i += 37) {
    EXPECT_EQ(back.points[i].x_m, cloud.points[i].x_m);
    EXPECT_EQ(back.points[i].z_m, cloud.points[i].z_m);
    EXPECT_EQ(back.points[i].reflectivity, cloud.points[i].reflectivity);
  }
}

TEST(PointCloudCsv, HeaderOptionalReflectivityOptionalBadPointsDropped) {
  const fbd::testing::TempDir tmp;
  const fs::path dir = tmp.path();
  write_file(dir / "with_header.csv",
             "x,y,z,reflectivity\n1.0,2.0,3.0,40\n\n0,0,0,0\n-4.5, 6 ,7e-1,255\n");
  const PointCloud a = read_point_cloud(dir / "with_header.csv");
  EXPECT_EQ(a.format, "csv");
  ASSERT_EQ(a.points.size(), 2u);
  EXPECT_EQ(a.dropped_no_return, 1u);
  EXPECT_FLOAT_EQ(a.points[1].x_m, -4.5f);
  EXPECT_FLOAT_EQ(a.points[1].z_m, 0.7f);
  EXPECT_EQ(a.points[1].reflectivity, 255);

  write_file(dir / "bare.csv", "1,2,3\nnan,1,1\n4,5,6\n");
  const PointCloud b = read_point_cloud(dir / "bare.csv");
  ASSERT_EQ(b.points.size(), 2u);
  EXPECT_EQ(b.dropped_non_finite, 1u);
  EXPECT_FLOAT_EQ(b.points[0].x_m, 1.0f);  // the first line is data, not a header
  EXPECT_EQ(b.points[0].reflectivity, 0);
}

TEST(PointCloudCsv, ErrorsNameTheLine) {
  const fbd::testing::TempDir tmp;
  const fs::path dir = tmp.path();
  write_file(dir / "bad_number.csv", "x,y,z\n1,2,3\n1,two,3\n");
  expect_input_error(dir / "bad_number.csv", "line 3");
  write_file(dir / "bad_columns.csv", "1,2,3\n1,2\n");
  expect_input_error(dir / "bad_columns.csv", "line 2");
  write_file(dir / "bad_reflectivity.csv", "1,2,3,300\n");
  expect_input_error(dir / "bad_reflectivity.csv", "line 1: reflectivity 300");
  write_file(dir / "header_only.csv", "x,y,z\n");
  expect_input_error(dir / "header_only.csv", "no points");
}

TEST(PointCloudCsv, WriterRoundTripWithinATenthOfAMillimetre) {
  const fbd::testing::TempDir tmp;
  const PointCloud cloud = sample_cloud();
  const fs::path path = tmp / "written.csv";
  write_point_cloud(path, cloud);
  const PointCloud back = read_point_cloud(path);
  ASSERT_EQ(back.points.size(), cloud.points.size());
  for (size_t i = 0; i < cloud.points.size(); ++i) {
    EXPECT_NEAR(back.points[i].y_m, cloud.points[i].y_m, 5.1e-5);
    EXPECT_EQ(back.points[i].reflectivity, cloud.points[i].reflectivity);
  }
}

TEST(PointCloudDispatch, UnknownOrMissingFilesAreInputErrors) {
  const fbd::testing::TempDir tmp;
  const fs::path dir = tmp.path();
  write_file(dir / "cloud.xyz", "1 2 3\n");
  expect_input_error(dir / "cloud.xyz", "unknown point cloud format");
  expect_input_error(dir / "nothing_here.pcd", "no such file");
  write_file(dir / "fake.lvx", "not livox at all, just text\n");
  expect_input_error(dir / "fake.lvx", "bad signature");
}

}  // namespace
}  // namespace fbd::io
