#include "fbd/train/epoch_plan.h"

#include <algorithm>

#include "fbd/core/error.h"
#include "fbd/core/seeded_draw.h"

namespace fbd::train {

std::vector<PlannedBuffer> plan_epoch(std::vector<int64_t> rows, const PlanOptions& o,
                                      int64_t epoch) {
  if (o.world_size < 1 || o.rank < 0 || o.rank >= o.world_size)
    throw_internal_error("epoch plan", "rank outside the world");
  if (o.batch_size < 1 || o.batch_size % o.world_size != 0)
    throw_input_error("--batch-size", std::to_string(o.batch_size) + " does not divide among " +
                                          std::to_string(o.world_size) + " processes");
  std::sort(rows.begin(), rows.end());
  const int64_t block = std::max<int64_t>(1, o.block_rows);
  std::vector<std::vector<int64_t>> blocks;
  for (size_t i = 0; i < rows.size(); i += static_cast<size_t>(block))
    blocks.emplace_back(rows.begin() + static_cast<long>(i),
                        rows.begin() + static_cast<long>(std::min(rows.size(), i + block)));
  SeededDraw draw(mix_seed(o.seed, static_cast<uint64_t>(epoch)));
  if (o.shuffle) draw.shuffle(blocks);

  // Rows kept: a subset of the shuffled order when max_rows asks for one.
  int64_t budget = o.max_rows > 0 ? std::min<int64_t>(o.max_rows, static_cast<int64_t>(rows.size()))
                                  : static_cast<int64_t>(rows.size());
  if (o.drop_last) budget -= budget % o.batch_size;
  const int64_t local = o.batch_size / o.world_size;

  std::vector<PlannedBuffer> plan;
  int64_t batch_index = 0;
  for (size_t b = 0; b < blocks.size() && budget > 0; b += static_cast<size_t>(o.shuffle_blocks)) {
    std::vector<int64_t> buffer_rows;
    for (size_t k = b; k < std::min(blocks.size(), b + static_cast<size_t>(o.shuffle_blocks)); ++k)
      buffer_rows.insert(buffer_rows.end(), blocks[k].begin(), blocks[k].end());
    if (o.shuffle) draw.shuffle(buffer_rows);
    // Whole global batches only, except a last partial one when kept.
    int64_t take = std::min<int64_t>(budget, static_cast<int64_t>(buffer_rows.size()));
    const bool last_buffer = take == budget;
    if (!last_buffer || o.drop_last) take -= take % o.batch_size;
    // Rows left over from a buffer are dropped for this epoch; a new epoch
    // draws a new order, so every row is seen.
    buffer_rows.resize(static_cast<size_t>(take));
    budget -= take;
    if (buffer_rows.empty()) continue;

    PlannedBuffer buffer;
    for (int64_t first = 0; first < take; first += o.batch_size) {
      const int64_t n = std::min<int64_t>(o.batch_size, take - first);
      PlannedBatch batch;
      batch.index = batch_index++;
      batch.seed = mix_seed(mix_seed(o.seed, static_cast<uint64_t>(epoch) + 0x5eed), batch.index);
      // A partial last batch splits as evenly as it can.
      const int64_t per = o.drop_last ? local : (n + o.world_size - 1) / o.world_size;
      const int64_t lo = std::min<int64_t>(n, o.rank * per), hi = std::min<int64_t>(n, lo + per);
      batch.rows.assign(buffer_rows.begin() + first + lo, buffer_rows.begin() + first + hi);
      buffer.batches.push_back(std::move(batch));
    }
    // Read only what this rank uses, as ranges of consecutive rows.
    std::vector<int64_t> used;
    for (const auto& batch : buffer.batches)
      used.insert(used.end(), batch.rows.begin(), batch.rows.end());
    std::sort(used.begin(), used.end());
    for (size_t i = 0; i < used.size();) {
      size_t j = i + 1;
      while (j < used.size() && used[j] <= used[j - 1] + 8) ++j;  // small gaps: one read
      buffer.reads.emplace_back(used[i], used[j - 1] + 1);
      i = j;
    }
    plan.push_back(std::move(buffer));
  }
  return plan;
}

int64_t batch_count(const std::vector<PlannedBuffer>& plan) {
  int64_t n = 0;
  for (const auto& b : plan) n += static_cast<int64_t>(b.batches.size());
  return n;
}

}  // namespace fbd::train
