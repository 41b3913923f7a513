#include "fbd/train/batch_loader.h"

#include <ATen/ATen.h>

#include <chrono>
#include <unordered_map>

#include "fbd/core/error.h"

namespace fbd::train {

BatchLoader::BatchLoader(std::vector<PlannedBuffer> plan, ReadRows read, Prepare prepare,
                         int64_t skip_batches, int prefetch)
    : plan_(std::move(plan)),
      read_(std::move(read)),
      prepare_(std::move(prepare)),
      skip_(skip_batches),
      prefetch_(static_cast<size_t>(std::max(1, prefetch))) {
  thread_ = std::thread([this] { run(); });
}

BatchLoader::~BatchLoader() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  changed_.notify_all();
  if (thread_.joinable()) thread_.join();
}

void BatchLoader::run() {
  try {
    for (const PlannedBuffer& buffer : plan_) {
      bool wanted = false;
      for (const auto& b : buffer.batches) wanted = wanted || b.index >= skip_;
      if (!wanted) continue;
      // One read per range; fields joined along the rows.
      std::vector<TensorMap> parts;
      std::unordered_map<int64_t, int64_t> position;
      int64_t offset = 0;
      for (const auto& [first, end] : buffer.reads) {
        parts.push_back(read_(first, end));
        for (int64_t r = first; r < end; ++r) position[r] = offset + (r - first);
        offset += end - first;
      }
      TensorMap block;
      for (const auto& [name, first_part] : parts.front()) {
        std::vector<at::Tensor> pieces;
        for (const auto& part : parts) pieces.push_back(part.at(name));
        block[name] = pieces.size() == 1 ? first_part : at::cat(pieces, 0);
      }
      for (const PlannedBatch& batch : buffer.batches) {
        if (batch.index < skip_) continue;
        std::vector<int64_t> at_rows;
        for (int64_t r : batch.rows) at_rows.push_back(position.at(r));
        const at::Tensor index = at::tensor(at_rows, at::kLong);
        TensorMap rows;
        for (const auto& [name, t] : block) rows[name] = t.index_select(0, index);
        TensorMap ready = prepare_(std::move(rows), batch.seed);
        std::unique_lock<std::mutex> lock(mutex_);
        changed_.wait(lock, [&] { return stop_ || ready_.size() < prefetch_; });
        if (stop_) return;
        ready_.emplace_back(batch.index, std::move(ready));
        changed_.notify_all();
      }
    }
  } catch (...) {
    std::lock_guard<std::mutex> lock(mutex_);
    error_ = std::current_exception();
  }
  std::lock_guard<std::mutex> lock(mutex_);
  done_ = true;
  changed_.notify_all();
}

std::optional<std::pair<int64_t, TensorMap>> BatchLoader::next() {
  const auto t0 = std::chrono::steady_clock::now();
  std::unique_lock<std::mutex> lock(mutex_);
  changed_.wait(lock, [&] { return !ready_.empty() || done_; });
  wait_s_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (!ready_.empty()) {
    auto out = std::move(ready_.front());
    ready_.pop_front();
    changed_.notify_all();
    return out;
  }
  if (error_) std::rethrow_exception(error_);
  return std::nullopt;
}

}  // namespace fbd::train
