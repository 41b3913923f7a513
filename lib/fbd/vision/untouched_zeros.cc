#include "fbd/vision/untouched_zeros.h"

#include "fbd/core/mapped_memory.h"

namespace fbd::vision {

cv::Mat untouched_zeros(cv::Size size, int type) {
  constexpr size_t kMinBytes = 64 << 10;  // below this, the heap's own pages are cheaper
  if (static_cast<size_t>(size.area()) * CV_ELEM_SIZE(type) < kMinBytes)
    return cv::Mat::zeros(size, type);
  // Fresh anonymous mappings are zero and cost nothing until touched.
  cv::Mat m;
  m.allocator = mapped_allocator(PageSize::kSmall);
  m.create(size, type);
  return m;
}

}  // namespace fbd::vision
