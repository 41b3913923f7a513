#pragma once
// Frames of one size handed out from blocks of huge pages
// (`core/mapped_memory.h`), for a reader whose caller keeps every frame it
// decodes (a window of them): 80 full-resolution frames are 221 MB, which a
// new process would otherwise fault in 4 KiB at a time.
#include <opencv2/core.hpp>

namespace fbd::io {

class FrameBlocks {
 public:
  // A rows × cols image of `type`, uninitialised. Each shares its block,
  // which is released when its last frame is; frames smaller than half a
  // huge page come from the heap.
  cv::Mat take(int rows, int cols, int type);

 private:
  cv::Mat block_;
  int frame_rows_ = 0;
  int per_block_ = 0;
  int used_ = 0;
};

}  // namespace fbd::io
