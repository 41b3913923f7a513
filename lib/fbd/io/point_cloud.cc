#include "fbd/io/point_cloud.h"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>

#include "fbd/core/atomic_file.h"
#include "fbd/core/error.h"
#include "fbd/core/math_constants.h"
#include "fbd/io/lvx.h"

namespace fbd::io {
namespace fs = std::filesystem;

LidarPoint apply_extrinsic(const LidarExtrinsic& e, const LidarPoint& p) {
  if (is_no_return(p)) return p;
  const double cr = std::cos(e.roll_deg * kRadPerDeg), sr = std::sin(e.roll_deg * kRadPerDeg);
  const double cp = std::cos(e.pitch_deg * kRadPerDeg), sp = std::sin(e.pitch_deg * kRadPerDeg);
  const double cy = std::cos(e.yaw_deg * kRadPerDeg), sy = std::sin(e.yaw_deg * kRadPerDeg);
  // R = Rz(yaw) * Ry(pitch) * Rx(roll), written out.
  const double r[3][3] = {{cp * cy, sr * sp * cy - cr * sy, cr * sp * cy + sr * sy},
                          {cp * sy, sr * sp * sy + cr * cy, cr * sp * sy - sr * cy},
                          {-sp, sr * cp, cr * cp}};
  const double v[3] = {p.x_m, p.y_m, p.z_m};
  const double t[3] = {e.x_m, e.y_m, e.z_m};
  double out[3];
  for (int i = 0; i < 3; ++i) out[i] = r[i][0] * v[0] + r[i][1] * v[1] + r[i][2] * v[2] + t[i];
  return {static_cast<float>(out[0]), static_cast<float>(out[1]), static_cast<float>(out[2]),
          p.reflectivity};
}

size_t LidarRecording::point_count() const {
  size_t n = 0;
  for (const LidarFrame& f : frames) n += f.points.size();
  return n;
}

namespace {

// Adds `p` to `cloud` unless it is a no-return or not finite; counts what it drops.
void keep_point(PointCloud& cloud, const LidarPoint& p) {
  if (!std::isfinite(p.x_m) || !std::isfinite(p.y_m) || !std::isfinite(p.z_m)) {
    ++cloud.dropped_non_finite;
  } else if (is_no_return(p)) {
    ++cloud.dropped_no_return;
  } else {
    cloud.points.push_back(p);
  }
}

std::string lower_extension(const fs::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext;
}

std::string trim(const std::string& s) {
  const auto begin = s.find_first_not_of(" \t\r\n");
  if (begin == std::string::npos) return {};
  const auto end = s.find_last_not_of(" \t\r\n");
  return s.substr(begin, end - begin + 1);
}

std::vector<std::string> split_commas(const std::string& line) {
  std::vector<std::string> fields;
  std::stringstream stream(line);
  std::string field;
  while (std::getline(stream, field, ',')) fields.push_back(trim(field));
  if (!line.empty() && line.back() == ',') fields.emplace_back();
  return fields;
}

bool parse_number(const std::string& text, double* value) {
  if (text.empty()) return false;
  char* end = nullptr;
  errno = 0;
  *value = std::strtod(text.c_str(), &end);
  return end == text.c_str() + text.size() && errno != ERANGE;
}

}  // namespace

PointCloud merge_frames(const LidarRecording& recording) {
  PointCloud cloud;
  cloud.points.reserve(recording.point_count());
  for (const LidarFrame& frame : recording.frames) {
    for (const LidarPoint& p : frame.points) keep_point(cloud, p);
  }
  cloud.format =
      "lvx" + std::to_string(recording.version_major) +
      (recording.version_major == 1 ? "." + std::to_string(recording.version_minor) : "");
  return cloud;
}

PointCloud read_point_cloud_csv(const fs::path& path) {
  std::ifstream in(path);
  if (!in) throw_input_error(path.string(), "cannot open file");
  PointCloud cloud;
  cloud.format = "csv";
  std::string raw;
  size_t line_number = 0;
  size_t rows = 0;
  bool first_content_line = true;
  while (std::getline(in, raw)) {
    ++line_number;
    const std::string line = trim(raw);
    if (line.empty() || line[0] == '#') continue;
    const std::vector<std::string> fields = split_commas(line);
    double values[4] = {0, 0, 0, 0};
    bool numeric = fields.size() == 3 || fields.size() == 4;
    for (size_t i = 0; numeric && i < fields.size(); ++i)
      numeric = parse_number(fields[i], &values[i]);
    const std::string where = "line " + std::to_string(line_number);
    if (!numeric) {
      double ignored;
      if (first_content_line && !fields.empty() && !parse_number(fields[0], &ignored)) {
        first_content_line = false;  // a header line such as "x,y,z,reflectivity"
        continue;
      }
      throw_input_error(
          path.string(),
          where + ": expected x,y,z or x,y,z,reflectivity numbers, got \"" + line + "\"");
    }
    first_content_line = false;
    if (fields.size() == 4 && !(values[3] >= 0.0 && values[3] <= 255.0)) {
      throw_input_error(path.string(),
                        where + ": reflectivity " + fields[3] + " is outside 0..255");
    }
    ++rows;
    keep_point(cloud,
               {static_cast<float>(values[0]), static_cast<float>(values[1]),
                static_cast<float>(values[2]), static_cast<uint8_t>(std::lround(values[3]))});
  }
  if (in.bad()) throw_input_error(path.string(), "read failed");
  if (rows == 0) throw_input_error(path.string(), "contains no points");
  return cloud;
}

void write_point_cloud_csv(const fs::path& path, const PointCloud& cloud) {
  std::string out = "x_m,y_m,z_m,reflectivity\n";
  out.reserve(out.size() + cloud.points.size() * 32);
  char line[96];
  for (const LidarPoint& p : cloud.points) {
    std::snprintf(line, sizeof(line), "%.4f,%.4f,%.4f,%d\n", p.x_m, p.y_m, p.z_m, p.reflectivity);
    out += line;
  }
  write_text_file_atomic(path, out);
}

PointCloud read_point_cloud(const fs::path& path) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) throw_input_error(path.string(), "no such file");
  char head[16] = {};
  {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw_input_error(path.string(), "cannot open file");
    in.read(head, sizeof(head));
  }
  const std::string ext = lower_extension(path);
  if (is_lvx_file(path) || ext == ".lvx" || ext == ".lvx2") return merge_frames(read_lvx(path));
  if (std::strncmp(head, "ply", 3) == 0) return read_point_cloud_ply(path);
  if (std::strncmp(head, "# .PCD", 6) == 0 || std::strncmp(head, "VERSION", 7) == 0) {
    return read_point_cloud_pcd(path);
  }
  if (ext == ".pcd") return read_point_cloud_pcd(path);
  if (ext == ".ply") return read_point_cloud_ply(path);
  if (ext == ".csv" || ext == ".txt") return read_point_cloud_csv(path);
  throw_input_error(path.string(),
                    "unknown point cloud format (expected .lvx, .lvx2, .pcd, .ply or .csv)");
}

void write_point_cloud(const fs::path& path, const PointCloud& cloud) {
  const std::string ext = lower_extension(path);
  if (ext == ".pcd") return write_point_cloud_pcd(path, cloud);
  if (ext == ".ply") return write_point_cloud_ply(path, cloud);
  if (ext == ".csv") return write_point_cloud_csv(path, cloud);
  throw_input_error(path.string(), "cannot write point clouds as \"" + ext +
                                       "\" (use .pcd, .ply or .csv; LVX through write_lvx)");
}

}  // namespace fbd::io
