#pragma once
// The store's single-collision pair sets (docs/formats.md, /pairs/<split>):
// each sequence's pairs as its part file holds them, with the impact clip
// of every other-object pair (PairKind::kOtherImpact) taken from a sequence
// of the same split that shows another object, drawn by seed.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "fbd/dataset/multi_pair_set.h"
#include "fbd/io/h5_store.h"

namespace fbd::dataset {

// Appends the pairs of sequence `refs[index]` (read from `part`) to
// /pairs/<split> of `store`. An other-object pair with no sequence to
// borrow from is dropped rather than mislabelled. Returns the pairs appended.
int append_single_pairs(const io::H5Store& part, const std::vector<SequenceRef>& refs, size_t index,
                        uint64_t seed, io::H5Store& store);

}  // namespace fbd::dataset
