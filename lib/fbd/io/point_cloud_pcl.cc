// PCD and PLY through PCL. PCL types stay in this file: the public header only
// speaks fbd::io::PointCloud.
#include <pcl/PCLPointCloud2.h>
#include <pcl/console/print.h>
#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "fbd/core/atomic_file.h"
#include "fbd/core/error.h"
#include "fbd/io/point_cloud.h"

namespace fbd::io {
namespace fs = std::filesystem;

namespace {

const pcl::PCLPointField* find_field(const pcl::PCLPointCloud2& cloud, const std::string& name) {
  for (const pcl::PCLPointField& f : cloud.fields) {
    if (f.name == name) return &f;
  }
  return nullptr;
}

size_t field_type_bytes(uint8_t datatype) {
  switch (datatype) {
    case pcl::PCLPointField::INT8:
    case pcl::PCLPointField::UINT8:
      return 1;
    case pcl::PCLPointField::INT16:
    case pcl::PCLPointField::UINT16:
      return 2;
    case pcl::PCLPointField::INT32:
    case pcl::PCLPointField::UINT32:
    case pcl::PCLPointField::FLOAT32:
      return 4;
    case pcl::PCLPointField::FLOAT64:
      return 8;
    default:
      return 0;
  }
}

template <typename T>
double load_as(const uint8_t* at) {
  T v;
  std::memcpy(&v, at, sizeof(T));
  return static_cast<double>(v);
}

double field_value(const uint8_t* at, uint8_t datatype) {
  switch (datatype) {
    case pcl::PCLPointField::INT8:
      return load_as<int8_t>(at);
    case pcl::PCLPointField::UINT8:
      return load_as<uint8_t>(at);
    case pcl::PCLPointField::INT16:
      return load_as<int16_t>(at);
    case pcl::PCLPointField::UINT16:
      return load_as<uint16_t>(at);
    case pcl::PCLPointField::INT32:
      return load_as<int32_t>(at);
    case pcl::PCLPointField::UINT32:
      return load_as<uint32_t>(at);
    case pcl::PCLPointField::FLOAT32:
      return load_as<float>(at);
    case pcl::PCLPointField::FLOAT64:
      return load_as<double>(at);
    default:
      return std::nan("");
  }
}

// Copies x, y, z and (when present) intensity or reflectivity out of a generic
// PCL blob, whatever the numeric types, so clouds from other tools load too.
PointCloud from_blob(const fs::path& path, const pcl::PCLPointCloud2& blob, const char* format) {
  const size_t count = static_cast<size_t>(blob.width) * blob.height;
  if (count == 0) throw_input_error(path.string(), "contains no points");
  const pcl::PCLPointField* axes[3] = {find_field(blob, "x"), find_field(blob, "y"),
                                       find_field(blob, "z")};
  const pcl::PCLPointField* refl = find_field(blob, "intensity");
  if (refl == nullptr) refl = find_field(blob, "reflectivity");
  for (const pcl::PCLPointField* f : axes) {
    if (f == nullptr) throw_input_error(path.string(), "has no x, y and z fields");
  }
  const pcl::PCLPointField* used[4] = {axes[0], axes[1], axes[2], refl};
  for (const pcl::PCLPointField* f : used) {
    if (f == nullptr) continue;
    const size_t bytes = field_type_bytes(f->datatype);
    if (bytes == 0 || f->offset + bytes > blob.point_step) {
      throw_input_error(path.string(), "field " + f->name + " has an unusable type or offset");
    }
  }
  if (blob.row_step < static_cast<size_t>(blob.width) * blob.point_step ||
      blob.data.size() < static_cast<size_t>(blob.height) * blob.row_step) {
    throw_input_error(path.string(), "point data is shorter than its header promises");
  }

  PointCloud cloud;
  cloud.format = format;
  cloud.points.reserve(count);
  for (size_t row = 0; row < blob.height; ++row) {
    for (size_t col = 0; col < blob.width; ++col) {
      const uint8_t* p = blob.data.data() + row * blob.row_step + col * blob.point_step;
      const double x = field_value(p + axes[0]->offset, axes[0]->datatype);
      const double y = field_value(p + axes[1]->offset, axes[1]->datatype);
      const double z = field_value(p + axes[2]->offset, axes[2]->datatype);
      double r = refl ? field_value(p + refl->offset, refl->datatype) : 0.0;
      r = std::isfinite(r) ? std::clamp(std::round(r), 0.0, 255.0) : 0.0;
      LidarPoint point{static_cast<float>(x), static_cast<float>(y), static_cast<float>(z),
                       static_cast<uint8_t>(r)};
      if (!std::isfinite(point.x_m) || !std::isfinite(point.y_m) || !std::isfinite(point.z_m)) {
        ++cloud.dropped_non_finite;
      } else if (is_no_return(point)) {
        ++cloud.dropped_no_return;
      } else {
        cloud.points.push_back(point);
      }
    }
  }
  return cloud;
}

pcl::PointCloud<pcl::PointXYZI> to_pcl(const PointCloud& cloud) {
  pcl::PointCloud<pcl::PointXYZI> out;
  out.reserve(cloud.points.size());
  for (const LidarPoint& p : cloud.points) {
    pcl::PointXYZI q;
    q.x = p.x_m;
    q.y = p.y_m;
    q.z = p.z_m;
    q.intensity = p.reflectivity;
    out.push_back(q);
  }
  out.width = static_cast<uint32_t>(out.size());
  out.height = 1;
  out.is_dense = true;
  return out;
}

constexpr uint64_t kMaxPcdCount = std::numeric_limits<int32_t>::max();

// PCL's header reader goes on reading lines after DATA until one is neither
// empty, a comment nor a header keyword (each matched as a prefix), so point
// data whose first bytes spell FIELDS, SIZE, ... is parsed as header again:
// found by fuzzing, PCL then asked for 100 TB. `in` stands at the data.
void check_data_not_header(const fs::path& path, std::istream& in) {
  static const char* const kPclKeys[] = {"VERSION",   "FIELDS", "COLUMNS", "SIZE",
                                         "TYPE",      "COUNT",  "WIDTH",   "HEIGHT",
                                         "VIEWPOINT", "POINTS", "DATA"};
  std::string line;
  for (int lines = 0; lines < 64 && std::getline(in, line); ++lines) {
    if (line.empty()) continue;
    const size_t start = line.find_first_not_of(" \t\r\v\f");
    if (start == std::string::npos) return;
    if (line[start] == '#') continue;
    for (const char* key : kPclKeys)
      if (line.compare(start, std::strlen(key), key) == 0)
        throw_input_error(path.string(), std::string("PCD: the point data begins like a ") + key +
                                             " header line, which PCL would read as one");
    return;
  }
}

// PCL trusts the header it parses (garbage input can crash it), so the header
// and the amount of binary data are checked here first.
void check_pcd_header(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw_input_error(path.string(), "cannot open file");
  std::map<std::string, std::vector<std::string>> keys;
  std::string line;
  std::string data_kind;
  size_t header_lines = 0;
  while (data_kind.empty() && std::getline(in, line)) {
    if (++header_lines > 64) break;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty() || line[0] == '#') continue;
    // The header is ASCII; PCL misreads a field name with other bytes in it
    // (found by fuzzing: it appended 100 TB to a string).
    for (const char c : line)
      if (static_cast<unsigned char>(c) < 0x20 && c != '\t') {
        throw_input_error(path.string(),
                          "PCD header: a control byte in \"" + line.substr(0, 40) + "\"");
      } else if (static_cast<unsigned char>(c) >= 0x7f) {
        throw_input_error(path.string(),
                          "PCD header: a byte that is not ASCII in \"" + line.substr(0, 40) + "\"");
      }
    std::istringstream words(line);
    std::string key, value;
    words >> key;
    if (key.empty()) continue;
    // PCL steps over lines it does not know and reads the binary data from
    // the wrong place; a repeated or early key would size its fields apart
    // from ours. Only the header the PCD format defines passes.
    static const std::vector<std::string> kKeys = {"VERSION", "FIELDS", "SIZE",   "TYPE",
                                                   "COUNT",   "WIDTH",  "HEIGHT", "VIEWPOINT",
                                                   "POINTS",  "DATA"};
    if (std::find(kKeys.begin(), kKeys.end(), key) == kKeys.end())
      throw_input_error(path.string(), "PCD header: unknown line \"" + line.substr(0, 40) + "\"");
    if (keys.count(key)) throw_input_error(path.string(), "PCD header: " + key + " given twice");
    if ((key == "SIZE" || key == "TYPE" || key == "COUNT") && !keys.count("FIELDS"))
      throw_input_error(path.string(), "PCD header: " + key + " before FIELDS");
    std::vector<std::string>& values = keys[key];
    while (words >> value) values.push_back(value);
    if (key == "DATA") data_kind = values.empty() ? "?" : values[0];
  }
  if (data_kind.empty())
    throw_input_error(path.string(), "not a PCD file: no DATA line in the header");
  for (const char* required : {"FIELDS", "SIZE", "TYPE", "WIDTH"}) {
    if (keys[required].empty()) {
      throw_input_error(path.string(), std::string("PCD header has no ") + required + " line");
    }
  }
  const size_t field_count = keys["FIELDS"].size();
  std::vector<std::string> counts = keys["COUNT"];
  if (counts.empty()) counts.assign(field_count, "1");
  if (keys["SIZE"].size() != field_count || keys["TYPE"].size() != field_count ||
      counts.size() != field_count) {
    throw_input_error(path.string(), "PCD header: FIELDS, SIZE, TYPE and COUNT disagree in length");
  }
  auto as_count = [&](const std::string& text, const char* what) {
    char* end = nullptr;
    const unsigned long long v = std::strtoull(text.c_str(), &end, 10);
    if (text.empty() || *end != '\0' || text[0] == '-') {
      throw_input_error(path.string(),
                        std::string("PCD header: bad ") + what + " \"" + text + "\"");
    }
    // PCL keeps these in 32-bit ints; larger ones (strtoull saturates) made
    // our byte count wrap and PCL read past the data (found by fuzzing).
    if (v > kMaxPcdCount) {
      throw_input_error(path.string(), std::string("PCD header: ") + what + " " +
                                           text.substr(0, 24) + " is too large");
    }
    return static_cast<uint64_t>(v);
  };
  uint64_t point_bytes = 0;
  for (size_t i = 0; i < field_count; ++i) {
    const uint64_t size = as_count(keys["SIZE"][i], "SIZE");
    const std::string& type = keys["TYPE"][i];
    if ((size != 1 && size != 2 && size != 4 && size != 8) ||
        (type != "I" && type != "U" && type != "F") || (type == "F" && size < 4)) {
      throw_input_error(path.string(), "PCD header: unsupported field " + keys["FIELDS"][i]);
    }
    point_bytes += size * as_count(counts[i], "COUNT");
  }
  if (point_bytes > kMaxPcdCount) throw_input_error(path.string(), "PCD header: points too large");
  const uint64_t width = as_count(keys["WIDTH"][0], "WIDTH");
  const uint64_t height = keys["HEIGHT"].empty() ? 1 : as_count(keys["HEIGHT"][0], "HEIGHT");
  const uint64_t points =
      keys["POINTS"].empty() ? width * height : as_count(keys["POINTS"][0], "POINTS");
  if (points == 0 || width == 0 || height == 0)
    throw_input_error(path.string(), "contains no points");
  if (points != width * height) {
    throw_input_error(path.string(), "PCD header: POINTS differs from WIDTH x HEIGHT");
  }
  if (points > kMaxPcdCount) throw_input_error(path.string(), "PCD header: too many points");
  const std::streamoff data_at = in.tellg();
  check_data_not_header(path, in);
  in.clear();
  in.seekg(0, std::ios::end);
  const uint64_t available = static_cast<uint64_t>(in.tellg() - data_at);
  if (data_kind == "binary") {
    if (available < points * point_bytes) {
      throw_input_error(path.string(), "binary point data is truncated");
    }
  } else if (data_kind == "binary_compressed") {
    if (available < 8) throw_input_error(path.string(), "compressed point data is truncated");
    uint32_t sizes[2];
    in.seekg(data_at);
    in.read(reinterpret_cast<char*>(sizes), sizeof(sizes));
    if (sizes[0] > available - 8 || sizes[1] != points * point_bytes) {
      throw_input_error(path.string(), "compressed point data is truncated or inconsistent");
    }
  } else if (data_kind != "ascii") {
    throw_input_error(path.string(), "PCD header: unknown DATA kind \"" + data_kind + "\"");
  }
}

// We report problems ourselves, naming the file; PCL's console chatter would
// only duplicate them.
void quiet_pcl() {
  pcl::console::setVerbosityLevel(pcl::console::L_ALWAYS);
}

void require_file(const fs::path& path) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) throw_input_error(path.string(), "no such file");
}

}  // namespace

PointCloud read_point_cloud_pcd(const fs::path& path) {
  require_file(path);
  check_pcd_header(path);
  quiet_pcl();
  pcl::PCLPointCloud2 blob;
  int rc = -1;
  try {
    rc = pcl::io::loadPCDFile(path.string(), blob);
  } catch (const std::exception& e) {
    throw_input_error(path.string(), std::string("not a readable PCD file: ") + e.what());
  }
  if (rc < 0) throw_input_error(path.string(), "not a readable PCD file");
  return from_blob(path, blob, "pcd");
}

PointCloud read_point_cloud_ply(const fs::path& path) {
  require_file(path);
  quiet_pcl();
  pcl::PCLPointCloud2 blob;
  int rc = -1;
  try {
    rc = pcl::io::loadPLYFile(path.string(), blob);
  } catch (const std::exception& e) {
    throw_input_error(path.string(), std::string("not a readable PLY file: ") + e.what());
  }
  if (rc < 0) throw_input_error(path.string(), "not a readable PLY file");
  return from_blob(path, blob, "ply");
}

void write_point_cloud_pcd(const fs::path& path, const PointCloud& cloud) {
  if (cloud.points.empty())
    throw_input_error(path.string(), "refusing to write a PCD with no points");
  quiet_pcl();
  AtomicFile file(path);
  int rc = -1;
  try {
    rc = pcl::io::savePCDFileBinary(file.temp_path().string(), to_pcl(cloud));
  } catch (const std::exception& e) {
    throw_input_error(path.string(), std::string("cannot write PCD: ") + e.what());
  }
  if (rc < 0) throw_input_error(path.string(), "cannot write PCD");
  file.commit();
}

void write_point_cloud_ply(const fs::path& path, const PointCloud& cloud) {
  if (cloud.points.empty())
    throw_input_error(path.string(), "refusing to write a PLY with no points");
  quiet_pcl();
  AtomicFile file(path);
  int rc = -1;
  try {
    rc = pcl::io::savePLYFileBinary(file.temp_path().string(), to_pcl(cloud));
  } catch (const std::exception& e) {
    throw_input_error(path.string(), std::string("cannot write PLY: ") + e.what());
  }
  if (rc < 0) throw_input_error(path.string(), "cannot write PLY");
  file.commit();
}

}  // namespace fbd::io
