#include "fbd/tool/openmp_policy.h"

#include <unistd.h>

#include <cstdlib>

namespace fbd::tool {

void restart_with_passive_openmp(char** argv) {
  if (std::getenv("OMP_WAIT_POLICY")) return;
  ::setenv("OMP_WAIT_POLICY", "PASSIVE", 1);
  ::execv("/proc/self/exe", argv);  // on failure, go on as we are
}

}  // namespace fbd::tool
