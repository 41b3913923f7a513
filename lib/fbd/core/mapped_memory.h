#pragma once
// Images whose memory is mapped from the kernel instead of taken from the
// heap. A fresh mapping is zero and costs nothing until it is touched; with
// huge pages, a window of full-resolution frames costs one page fault per
// 2 MiB instead of one per 4 KiB (a new process gets all its memory fresh,
// and on a virtual machine those faults cost more than decoding the frames).
namespace cv {
class MatAllocator;
}

namespace fbd {

enum class PageSize {
  kSmall,  // zero until written, and only written pages are ever mapped
  kHuge,   // transparent huge pages where the kernel grants them; not zeroed
};

// An allocator for cv::Mat (set `mat.allocator` before `create`). kSmall's
// memory goes back to the system when the last Mat sharing it is released;
// kHuge keeps a few hundred MiB of released blocks for the next allocation of
// the same size (as the heap would), so a process that decodes window after
// window faults its memory in once.
cv::MatAllocator* mapped_allocator(PageSize pages);

}  // namespace fbd
