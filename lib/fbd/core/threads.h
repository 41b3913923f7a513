#pragma once
// The one place that decides how many threads the workbench uses: LibTorch's
// intra-op pool (Debian's build defaults to one thread), OpenCV's pool and our
// own parallel loops all follow it.
#include <string>

namespace fbd {

// n <= 0 means all cores. Returns the count in effect.
int set_num_threads(int n);
int num_threads();
int hardware_threads();

std::string torch_version();

}  // namespace fbd
