#pragma once
// fbd-build-dataset's job: recordings + scans → store.h5 with its report.
#include <string>
#include <vector>

#include "fbd/dataset/build_config.h"

namespace fbd::dataset {

struct BuildSummary {
  int clips = 0, built = 0, skipped = 0;
  std::vector<std::string> failed;  // "clip: reason"
  bool assembled = false;           // store.h5 written (not for a shard)
};

// Builds every clip of the manifest (or of one shard) into part files, then —
// unless building a shard — assembles store.h5 and writes report.md,
// report.csv and events.csv. A clip that fails is reported and left out; the
// others still build. `merge_only` assembles existing parts without building.
BuildSummary build_dataset(const BuildConfig& config, bool merge_only = false);

}  // namespace fbd::dataset
