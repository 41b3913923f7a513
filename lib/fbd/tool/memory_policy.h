#pragma once
// Video frames are megabytes each and a window holds hundreds; glibc maps
// every allocation that large afresh and unmaps it on free, so each frame's
// pages fault in and are zeroed again (a quarter of fbd-measure's time on a
// virtual machine). Keeping freed memory in the heap lets the next window
// reuse it; the process's peak memory is what it would need anyway.
namespace fbd::tool {

// Idempotent; every command calls it (tool::Command) and so do benchmarks
// that time a command's library call.
void retain_freed_memory();

}  // namespace fbd::tool
