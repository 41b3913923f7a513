#pragma once
// Which rows each batch of an epoch holds, decided before any data is read,
// from the seed and the epoch alone: a resumed run replays the same order and
// each rank of a data-parallel run takes its slice of the same global batches.
//
// Rows are cut into blocks of consecutive rows (HDF5 decompresses whole
// chunks, so reading neighbours together is nearly free), the blocks are
// shuffled, and a few blocks at a time form a buffer whose rows are shuffled
// again and cut into batches.
#include <cstdint>
#include <utility>
#include <vector>

namespace fbd::train {

struct PlanOptions {
  int64_t batch_size = 32;  // global: all ranks together
  int64_t block_rows = 256;
  int64_t shuffle_blocks = 4;
  bool shuffle = true;    // false: rows in order (validation)
  bool drop_last = true;  // training drops a last, smaller batch
  int64_t max_rows = 0;   // > 0: only this many rows of the shuffled order
  int world_size = 1;
  int rank = 0;
  uint64_t seed = 1;
};

struct PlannedBatch {
  int64_t index = 0;          // in the epoch
  uint64_t seed = 0;          // for this batch's augmentation
  std::vector<int64_t> rows;  // this rank's slice, store rows
};

struct PlannedBuffer {
  std::vector<std::pair<int64_t, int64_t>> reads;  // [first, end) row ranges to read
  std::vector<PlannedBatch> batches;
};

// `rows` are the store rows to draw from (any order; they are sorted). Throws
// fbd::Error (input, --batch-size) when the global batch does not divide
// among the ranks.
std::vector<PlannedBuffer> plan_epoch(std::vector<int64_t> rows, const PlanOptions& options,
                                      int64_t epoch);

int64_t batch_count(const std::vector<PlannedBuffer>& plan);

}  // namespace fbd::train
