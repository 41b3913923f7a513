#include "fbd/core/mapped_memory.h"

#include <sys/mman.h>

#include <cstdint>
#include <mutex>
#include <new>
#include <opencv2/core.hpp>
#include <utility>
#include <vector>

namespace fbd {
namespace {

constexpr size_t kHugePage = size_t{2} << 20;
constexpr size_t kKeptBytes = size_t{384} << 20;  // released huge blocks kept for reuse

size_t round_up(size_t n, size_t unit) {
  return (n + unit - 1) / unit * unit;
}

// A mapping of `len` bytes (whole huge pages) that starts on a huge page: a
// huge page backs only an aligned 2 MiB range.
void* map_huge(size_t len) {
  void* p =
      mmap(nullptr, len + kHugePage, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
  if (p == MAP_FAILED) return nullptr;
  auto* base = static_cast<uint8_t*>(p);
  auto* start = reinterpret_cast<uint8_t*>(round_up(reinterpret_cast<uintptr_t>(base), kHugePage));
  if (start > base) munmap(base, static_cast<size_t>(start - base));
  const size_t tail = static_cast<size_t>(base + len + kHugePage - (start + len));
  if (tail > 0) munmap(start + len, tail);
  madvise(start, len, MADV_HUGEPAGE);
  return start;
}

class MappedAllocator : public cv::MatAllocator {
 public:
  explicit MappedAllocator(PageSize pages) : pages_(pages) {}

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
    void* p = pages_ == PageSize::kHuge ? take_huge(round_up(total, kHugePage))
                                        : mmap(nullptr, total, PROT_READ | PROT_WRITE,
                                               MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
    if (p == nullptr || p == MAP_FAILED) {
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
    if (!(u->flags & cv::UMatData::USER_ALLOCATED)) {
      if (pages_ == PageSize::kHuge)
        give_back_huge(u->origdata, round_up(u->size, kHugePage));
      else
        munmap(u->origdata, u->size);
    }
    delete u;
  }

 private:
  void* take_huge(size_t len) const {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      for (size_t i = 0; i < kept_.size(); ++i)
        if (kept_[i].second == len) {
          void* p = kept_[i].first;
          kept_.erase(kept_.begin() + static_cast<std::ptrdiff_t>(i));
          return p;
        }
    }
    return map_huge(len);
  }

  void give_back_huge(void* p, size_t len) const {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      size_t kept_bytes = 0;
      for (const auto& block : kept_) kept_bytes += block.second;
      if (kept_bytes + len <= kKeptBytes) {
        kept_.emplace_back(p, len);
        return;
      }
    }
    munmap(p, len);
  }

  PageSize pages_;
  mutable std::mutex mutex_;
  mutable std::vector<std::pair<void*, size_t>> kept_;  // released blocks and their sizes
};

}  // namespace

cv::MatAllocator* mapped_allocator(PageSize pages) {
  // Never destroyed: a Mat released during exit may still come back to it.
  static auto* small = new MappedAllocator(PageSize::kSmall);
  static auto* huge = new MappedAllocator(PageSize::kHuge);
  return pages == PageSize::kHuge ? huge : small;
}

}  // namespace fbd
