#pragma once
// Runs an epoch plan on a thread ahead of the math: reads each buffer's rows
// from the store, gathers every batch and prepares it (augmentation, network
// input), keeping up to `prefetch` batches ready. The consumer only waits
// when the store is slower than the model.
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <exception>
#include <functional>
#include <mutex>
#include <optional>
#include <thread>
#include <vector>

#include "fbd/train/epoch_plan.h"
#include "fbd/train/tensor_map.h"

namespace fbd::train {

class BatchLoader {
 public:
  // Rows [first, end) of every field, first dimension the row.
  using ReadRows = std::function<TensorMap(int64_t first, int64_t end)>;
  // A gathered batch → the tensors the step uses; `seed` is the batch's.
  using Prepare = std::function<TensorMap(TensorMap rows, uint64_t seed)>;

  // Batches with index < skip_batches are not read (a resumed epoch).
  BatchLoader(std::vector<PlannedBuffer> plan, ReadRows read, Prepare prepare,
              int64_t skip_batches = 0, int prefetch = 4);
  ~BatchLoader();
  BatchLoader(const BatchLoader&) = delete;
  BatchLoader& operator=(const BatchLoader&) = delete;

  // The next batch in plan order and its index; nullopt at the end. Rethrows
  // what the reading thread threw.
  std::optional<std::pair<int64_t, TensorMap>> next();
  // Seconds next() spent waiting for the thread so far.
  double wait_s() const { return wait_s_; }

 private:
  void run();

  std::vector<PlannedBuffer> plan_;
  ReadRows read_;
  Prepare prepare_;
  int64_t skip_;
  size_t prefetch_;
  std::mutex mutex_;
  std::condition_variable changed_;
  std::deque<std::pair<int64_t, TensorMap>> ready_;
  bool done_ = false;
  bool stop_ = false;
  std::exception_ptr error_;
  double wait_s_ = 0;
  std::thread thread_;
};

}  // namespace fbd::train
