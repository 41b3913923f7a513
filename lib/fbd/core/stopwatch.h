#pragma once
// Wall-clock seconds spent in a stage, for the commands' speed lines and
// stage splits (measured on a monotonic clock).
#include <chrono>

namespace fbd {

using Clock = std::chrono::steady_clock;

inline double seconds_since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

}  // namespace fbd
