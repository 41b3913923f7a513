#pragma once
// The store's multi-collision pair sets (docs/formats.md, /multi/<split>):
// sequences of one split composed into sequences with two or three
// collisions (multi_collision.h), their pairs and per-sequence rows, written
// once the single sequences are in the store.
#include <filesystem>
#include <string>
#include <vector>

#include "fbd/dataset/build_config.h"
#include "fbd/dataset/names.h"
#include "fbd/io/h5_store.h"

namespace fbd::dataset {

// A sequence of a part file, as the assembly lists them.
struct SequenceRef {
  std::filesystem::path part;  // its part file
  std::string id, object;
  Split split = Split::kTrain;
  std::vector<float> a_impact;
};

// Makes about `pair_count` multi-collision pairs of `split` from the
// sequences in `refs` (read from their parts) and writes /multi/<split>.
// Returns the number written.
int write_multi_pairs(io::H5Store& store, const std::vector<SequenceRef>& refs, Split split,
                      int pair_count, const BuildConfig& config);

}  // namespace fbd::dataset
