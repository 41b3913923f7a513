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

// Whether this thread is one of parallel_for's workers (of several): work
// inside such an item must not start a pool of its own, which would only
// contend for the same cores (a build of 24 clips took half as long again).
bool in_parallel_worker();

// Runs body(i) for i in [0, n) on OpenCV's pool, or on this thread when it
// already is one of parallel_for's workers: for fine-grained work within one
// item (the frames of one window). The first exception of an item is
// rethrown once all have run.
void parallel_items(int64_t n, const std::function<void(int64_t)>& body);

}  // namespace fbd
