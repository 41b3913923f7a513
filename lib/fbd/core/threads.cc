#include "fbd/core/threads.h"

#ifndef FBD_WITHOUT_TORCH
#include <ATen/Parallel.h>
#include <torch/version.h>
#endif

#include <atomic>
#include <opencv2/core.hpp>
#include <thread>

namespace fbd {
namespace {
std::atomic<int> g_threads{0};
}

int hardware_threads() {
  const unsigned n = std::thread::hardware_concurrency();
  return n == 0 ? 1 : static_cast<int>(n);
}

int set_num_threads(int n) {
  if (n <= 0) n = hardware_threads();
  g_threads = n;
#ifndef FBD_WITHOUT_TORCH
  at::set_num_threads(n);
#endif
  cv::setNumThreads(n);
  return n;
}

int num_threads() {
  const int n = g_threads.load();
  return n > 0 ? n : hardware_threads();
}

#ifdef FBD_WITHOUT_TORCH
std::string torch_version() { return "none"; }
#else
std::string torch_version() { return TORCH_VERSION; }
#endif

}  // namespace fbd
