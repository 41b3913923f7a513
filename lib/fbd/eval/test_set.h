#pragma once
// What evaluation reads from a store: every sequence's labels and where its
// recording lies, and the settings that built it. The test recordings are
// run through the inference pipeline again from their source files; the
// store's own video times (chosen with the known distance) are read only for
// the training split, to calibrate the physics method's offset.
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "fbd/dataset/build_config.h"
#include "fbd/train/training_store.h"

namespace fbd::eval {

struct StoreSequence {
  std::string id, clip_id, split;
  std::string object, material, motion, environment;
  std::string scene;  // the manifest's scene id; empty: the recording is its own
  double distance_m = 0;
  std::string source_video;            // as the manifest names it
  double t_onset_s = 0;                // the impact the sequence was built around
  std::map<int, double> video_time_s;  // per frame rate (training split only)
};

struct StoreRecordings {
  std::filesystem::path store_file;
  train::StoreProvenance provenance;
  dataset::BuildConfig build;  // the store's own settings
  std::vector<StoreSequence> sequences;
  // Test sequences grouped by recording, in store order.
  std::vector<std::vector<const StoreSequence*>> test_clips() const;
};

// Throws fbd::Error (input) naming the store for another format, a missing
// attribute, or a store without test sequences.
StoreRecordings read_store_recordings(const std::filesystem::path& store);

}  // namespace fbd::eval
