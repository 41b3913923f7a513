#pragma once
// Train/test split by recording: every sequence of a clip lands on the same
// side, and the manifest's split column wins where it is given.
#include <cstdint>
#include <string>
#include <vector>

#include "fbd/dataset/names.h"
#include "fbd/io/manifest.h"

namespace fbd::dataset {

// One split per manifest entry. Entries without a split are assigned by a
// hash of (seed, clip_id), or of (seed, scene) for the recordings of a named
// scene, which therefore share a side, so adding clips never moves existing
// ones. Throws
// fbd::Error (input) naming the clip for a split other than train or test.
std::vector<Split> assign_splits(const std::vector<io::ManifestEntry>& entries, double train_share,
                                 uint64_t seed);

}  // namespace fbd::dataset
