#include "fbd/vision/untouched_zeros.h"

#include <sys/mman.h>

#include <new>

namespace fbd::vision {
namespace {

// Fresh anonymous mappings are zero and cost nothing until touched.
class MappedZerosAllocator : public cv::MatAllocator {
 public:
  cv::UMatData* allocate(int dims, const int* sizes, int type, void* data, size_t* step,
                         cv::AccessFlag, cv::UMatUsageFlags) const override {
    size_t total = CV_ELEM_SIZE(type);
    for (int i = dims - 1; i >= 0; --i) {
      if (step) {
        if (data && step[i] != cv::Mat::AUTO_STEP)
          total = step[i];
        else
          step[i] = total;
      }
      total *= static_cast<size_t>(sizes[i]);
    }
    auto* u = new cv::UMatData(this);
    u->size = total;
    if (data) {
      u->data = u->origdata = static_cast<uchar*>(data);
      u->flags |= cv::UMatData::USER_ALLOCATED;
      return u;
    }
    void* p = mmap(nullptr, total, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
    if (p == MAP_FAILED) {
      delete u;
      throw std::bad_alloc();
    }
    u->data = u->origdata = static_cast<uchar*>(p);
    return u;
  }

  bool allocate(cv::UMatData* u, cv::AccessFlag, cv::UMatUsageFlags) const override {
    return u != nullptr;
  }

  void deallocate(cv::UMatData* u) const override {
    if (!u) return;
    if (!(u->flags & cv::UMatData::USER_ALLOCATED)) munmap(u->origdata, u->size);
    delete u;
  }
};

}  // namespace

cv::Mat untouched_zeros(cv::Size size, int type) {
  constexpr size_t kMinBytes = 64 << 10;  // below this, the heap's own pages are cheaper
  if (static_cast<size_t>(size.area()) * CV_ELEM_SIZE(type) < kMinBytes)
    return cv::Mat::zeros(size, type);
  static MappedZerosAllocator allocator;
  cv::Mat m;
  m.allocator = &allocator;
  m.create(size, type);
  return m;
}

}  // namespace fbd::vision
