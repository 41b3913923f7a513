#include "fbd/tool/memory_policy.h"

#include <malloc.h>

namespace fbd::tool {

void retain_freed_memory() {
  static const bool done = [] {
    // Large blocks from the heap, not fresh mappings; never hand freed
    // memory back; grow the heap in steps of several frames.
    mallopt(M_MMAP_THRESHOLD, 1 << 30);
    mallopt(M_TRIM_THRESHOLD, 1 << 30);
    mallopt(M_TOP_PAD, 64 << 20);
    return true;
  }();
  (void)done;
}

}  // namespace fbd::tool
