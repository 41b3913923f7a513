#include "fbd/core/parallel.h"

#include <algorithm>
#include <atomic>
#include <mutex>
#include <opencv2/core/utility.hpp>
#include <thread>

#include "fbd/core/threads.h"

namespace fbd {
namespace {
thread_local bool t_parallel_worker = false;
}

bool in_parallel_worker() {
  return t_parallel_worker;
}

void parallel_items(int64_t n, const std::function<void(int64_t)>& body) {
  if (n <= 0) return;
  if (n == 1 || t_parallel_worker) {
    for (int64_t i = 0; i < n; ++i) body(i);
    return;
  }
  std::exception_ptr first;
  std::mutex m;
  cv::parallel_for_(cv::Range(0, static_cast<int>(n)), [&](const cv::Range& r) {
    for (int i = r.start; i < r.end; ++i) {
      try {
        body(i);
      } catch (...) {
        const std::lock_guard<std::mutex> lock(m);
        if (!first) first = std::current_exception();
      }
    }
  });
  if (first) std::rethrow_exception(first);
}

std::vector<std::exception_ptr> parallel_for(int64_t n, const std::function<void(int64_t)>& body,
                                             int threads) {
  std::vector<std::exception_ptr> errors(static_cast<size_t>(std::max<int64_t>(n, 0)));
  if (n <= 0) return errors;
  if (threads <= 0) threads = num_threads();
  threads = static_cast<int>(std::min<int64_t>(threads, n));
  std::atomic<int64_t> next{0};
  auto worker = [&] {
    for (int64_t i = next++; i < n; i = next++) {
      try {
        body(i);
      } catch (...) {
        errors[static_cast<size_t>(i)] = std::current_exception();
      }
    }
  };
  if (threads == 1) {
    worker();
    return errors;
  }
  std::vector<std::thread> pool;
  for (int t = 0; t < threads; ++t)
    pool.emplace_back([&] {
      t_parallel_worker = true;
      worker();
    });
  for (auto& th : pool) th.join();
  return errors;
}

}  // namespace fbd
