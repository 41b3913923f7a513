#pragma once
// The manifest of a recording day: one row per clip. Its columns are the
// contract between fbd-simulate, a user's own recordings and fbd-build-dataset
// (docs/formats.md).
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace fbd::io {

struct ManifestEntry {
  std::string clip_id;
  std::filesystem::path video;  // as written (relative to the manifest folder)
  std::filesystem::path lidar;  // empty when the clip has no scan
  std::optional<double> distance_m;
  std::string object;
  std::string material;
  std::string motion;
  std::string environment;
  std::string split;  // "", "train" or "test"
  std::optional<double> anchor_azimuth_deg;
  std::optional<double> anchor_elevation_deg;
  // Recordings of one static scene from one place share an id: they go to
  // one split together, and their impacts anchor one scene depth fit.
  // Empty: the recording is its own scene.
  std::string scene;
  size_t line = 0;  // line in the manifest file, for messages
};

struct Manifest {
  std::filesystem::path path;  // the manifest file
  std::vector<ManifestEntry> entries;

  // Paths in entries are relative to the manifest's folder (absolute ones stay as they are).
  std::filesystem::path resolve(const std::filesystem::path& p) const;
};

// Column names in the canonical order; the first two are required.
const std::vector<std::string>& manifest_columns();

// Reads and validates a manifest. Throws fbd::Error (input) naming the file,
// line and column for missing or unknown columns, duplicate clip ids, bad
// numbers, a row with neither distance_m nor lidar, or an unknown split.
Manifest read_manifest(const std::filesystem::path& path);
// Writes a manifest with every canonical column (through a temporary file).
void write_manifest(const std::filesystem::path& path, const std::vector<ManifestEntry>& entries);

}  // namespace fbd::io
