#pragma once
// parallel_for over independent work items (clips, shards). Exceptions thrown
// by an item are captured per item so the rest of a batch still runs.
#include <cstdint>
#include <exception>
#include <functional>
#include <vector>

namespace fbd {

// Runs body(i) for i in [0, n) on up to `threads` workers (<= 0: num_threads()).
// Returns one exception_ptr per item (null where the item succeeded).
std::vector<std::exception_ptr> parallel_for(int64_t n, const std::function<void(int64_t)>& body,
                                             int threads = 0);

}  // namespace fbd
