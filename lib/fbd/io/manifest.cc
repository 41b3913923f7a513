#include "fbd/io/manifest.h"

#include <algorithm>
#include <cstdio>
#include <set>

#include "fbd/core/error.h"
#include "fbd/io/csv.h"

namespace fbd::io {
namespace fs = std::filesystem;

const std::vector<std::string>& manifest_columns() {
  static const std::vector<std::string> kColumns = {
      "clip_id", "video",  "lidar", "distance_m", "object", "material", "motion",
      "environment", "split", "anchor_azimuth_deg", "anchor_elevation_deg", "scene"};
  return kColumns;
}

fs::path Manifest::resolve(const fs::path& p) const {
  if (p.empty() || p.is_absolute()) return p;
  return path.parent_path() / p;
}

Manifest read_manifest(const fs::path& path) {
  const CsvTable t = CsvTable::read(path);
  const auto& known = manifest_columns();
  std::vector<std::string> unknown;
  for (const auto& h : t.header())
    if (std::find(known.begin(), known.end(), h) == known.end()) unknown.push_back(h);
  if (!unknown.empty()) {
    std::string list;
    for (const auto& u : unknown) list += (list.empty() ? "" : ", ") + u;
    throw_input_error(path.string(), "unknown column(s): " + list + " (known: clip_id, video, lidar, "
                                     "distance_m, object, material, motion, environment, split, "
                                     "anchor_azimuth_deg, anchor_elevation_deg, scene)");
  }
  for (const char* required : {"clip_id", "video"})
    if (!t.has_column(required)) throw_input_error(path.string(), std::string("missing column '") + required + "'");

  auto text = [&](size_t r, const char* c) { return t.has_column(c) ? t.cell(r, c) : std::string(); };
  auto number = [&](size_t r, const char* c) {
    return t.has_column(c) ? t.number(r, c) : std::optional<double>();
  };
  Manifest m;
  m.path = path;
  std::set<std::string> ids;
  for (size_t r = 0; r < t.rows(); ++r) {
    ManifestEntry e;
    e.line = t.line_of(r);
    e.clip_id = text(r, "clip_id");
    if (e.clip_id.empty()) t.fail(r, "clip_id", "empty clip id");
    if (e.clip_id.find_first_of("/\\") != std::string::npos) t.fail(r, "clip_id", "clip id must not contain slashes");
    if (!ids.insert(e.clip_id).second) t.fail(r, "clip_id", "duplicate clip id '" + e.clip_id + "'");
    e.video = text(r, "video");
    if (e.video.empty()) t.fail(r, "video", "empty video path");
    e.lidar = text(r, "lidar");
    e.distance_m = number(r, "distance_m");
    if (e.distance_m && *e.distance_m <= 0) t.fail(r, "distance_m", "distance must be positive");
    if (!e.distance_m && e.lidar.empty())
      t.fail(r, "distance_m", "neither distance_m nor a lidar scan is given");
    e.object = text(r, "object");
    e.material = text(r, "material");
    e.motion = text(r, "motion");
    e.environment = text(r, "environment");
    e.split = text(r, "split");
    if (!e.split.empty() && e.split != "train" && e.split != "test")
      t.fail(r, "split", "split must be empty, 'train' or 'test', got '" + e.split + "'");
    e.anchor_azimuth_deg = number(r, "anchor_azimuth_deg");
    e.anchor_elevation_deg = number(r, "anchor_elevation_deg");
    e.scene = text(r, "scene");
    m.entries.push_back(std::move(e));
  }
  return m;
}

namespace {
std::string format_number(const std::optional<double>& v) {
  if (!v) return "";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", *v);
  return buf;
}
}  // namespace

void write_manifest(const fs::path& path, const std::vector<ManifestEntry>& entries) {
  CsvWriter w(manifest_columns());
  for (const auto& e : entries)
    w.add_row({e.clip_id, e.video.generic_string(), e.lidar.generic_string(), format_number(e.distance_m),
               e.object, e.material, e.motion, e.environment, e.split,
               format_number(e.anchor_azimuth_deg), format_number(e.anchor_elevation_deg),
               e.scene});
  w.save(path);
}

}  // namespace fbd::io
