#pragma once
// The store as training reads it: opened once, checked (format, schema
// version), with every sequence's labels in memory. The layout's names come
// from dataset/store_schema.h, the one definition the builder writes with.
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "fbd/io/h5_store.h"

namespace fbd::train {

struct SequenceInfo {
  std::string id;       // /sequences/<id>
  std::string clip_id;  // the recording: validation is carved by it
  std::string split;    // train or test
  std::string object;
  std::string material;
  std::string motion;
  double distance_m = 0;
};

// Where a model's data came from, so evaluation can refuse a model that saw
// its test sequences or another store.
struct StoreProvenance {
  std::string path;  // as opened (absolute)
  int schema_version = 0;
  std::string fingerprint;  // hash of the build settings and sequence ids, hex
  int64_t sequences = 0;
};

class TrainingStore {
 public:
  // `path` is store.h5 or a folder holding it. Throws fbd::Error (input)
  // naming the file for a missing file, another format or schema version.
  static TrainingStore open(const std::filesystem::path& path);

  const io::H5Store& h5() const { return h5_; }
  const std::filesystem::path& path() const { return path_; }
  const std::vector<SequenceInfo>& sequences() const { return sequences_; }
  double audio_rate_hz() const { return audio_rate_hz_; }
  const StoreProvenance& provenance() const { return provenance_; }
  // Throws fbd::Error (input) naming the store when `group` is missing or empty.
  void require_group(const std::string& group, const std::string& task) const;

 private:
  TrainingStore(io::H5Store h5, std::filesystem::path path)
      : h5_(std::move(h5)), path_(std::move(path)) {}
  io::H5Store h5_;
  std::filesystem::path path_;
  std::vector<SequenceInfo> sequences_;
  double audio_rate_hz_ = 48000;
  StoreProvenance provenance_;
};

}  // namespace fbd::train
