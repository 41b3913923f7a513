#include "fbd/infer/segmentation_cache.h"

#include <cmath>

namespace fbd::infer {
namespace {
// A copy whose masks own their pixels: a caller that edits its masks in
// place must not change what the next run is given.
vision::MovingRegion deep_copy(const vision::MovingRegion& r) {
  vision::MovingRegion out = r;
  for (cv::Mat& m : out.masks) m = m.clone();
  return out;
}
}  // namespace

vision::MovingRegion SegmentationCache::segment(const clip::FrameWindow& window,
                                                size_t key_frame) {
  if (window.empty()) return vision::segment_moving_region(window.bgr, key_frame, options_);
  const Key key{std::llround(window.t_s.front() * 1e6), std::llround(window.t_s.back() * 1e6),
                window.size(), key_frame};
  {
    std::lock_guard<std::mutex> lock(mutex_);
    const auto found = regions_.find(key);
    if (found != regions_.end()) return deep_copy(found->second);
  }
  vision::MovingRegion region = vision::segment_moving_region(window.bgr, key_frame, options_);
  std::lock_guard<std::mutex> lock(mutex_);
  return deep_copy(regions_.emplace(key, std::move(region)).first->second);
}

}  // namespace fbd::infer
