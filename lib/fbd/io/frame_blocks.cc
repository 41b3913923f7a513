#include "fbd/io/frame_blocks.h"

#include <algorithm>

#include "fbd/core/mapped_memory.h"

namespace fbd::io {

cv::Mat FrameBlocks::take(int rows, int cols, int type) {
  constexpr size_t kBlockBytes = size_t{32} << 20;
  constexpr size_t kMinFrameBytes = size_t{1} << 20;
  const size_t frame_bytes =
      static_cast<size_t>(rows) * static_cast<size_t>(cols) * CV_ELEM_SIZE(type);
  if (frame_bytes < kMinFrameBytes) return cv::Mat(rows, cols, type);
  if (block_.empty() || used_ == per_block_ || rows != frame_rows_ || cols != block_.cols ||
      type != block_.type()) {
    per_block_ = static_cast<int>(std::max<size_t>(1, kBlockBytes / frame_bytes));
    frame_rows_ = rows;
    used_ = 0;
    cv::Mat block;
    block.allocator = mapped_allocator(PageSize::kHuge);
    block.create(rows * per_block_, cols, type);
    block_ = block;
  }
  const int first = used_++ * rows;
  return block_.rowRange(first, first + rows);
}

}  // namespace fbd::io
