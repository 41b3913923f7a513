#include "fbd/core/parallel.h"

#include <algorithm>
#include <atomic>
#include <thread>

#include "fbd/core/threads.h"

namespace fbd {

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
  for (int t = 0; t < threads; ++t) pool.emplace_back(worker);
  for (auto& th : pool) th.join();
  return errors;
}

}  // namespace fbd
