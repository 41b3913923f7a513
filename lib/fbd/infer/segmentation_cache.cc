#include "fbd/infer/segmentation_cache.h"

#include <cmath>

#include "fbd/vision/untouched_zeros.h"

namespace fbd::infer {
namespace {
// A copy whose masks own their pixels: a caller that edits its masks in
// place must not change what the next run is given. Each box bounds its
// mask, so only the box is copied into fresh zeros.
vision::MovingRegion deep_copy(const vision::MovingRegion& r) {
  vision::MovingRegion out = r;
  for (size_t k = 0; k < out.masks.size(); ++k) {
    cv::Mat& m = out.masks[k];
    if (m.empty()) continue;
    const cv::Rect box =
        k < r.boxes.size() ? r.boxes[k] & cv::Rect(0, 0, m.cols, m.rows) : cv::Rect();
    if (box.empty()) {
      m = m.clone();
      continue;
    }
    cv::Mat copy = vision::untouched_zeros(m.size(), m.type());
    m(box).copyTo(copy(box));
    m = copy;
  }
  for (auto& body : out.other_bodies) body = deep_copy(body);
  return out;
}
}  // namespace

vision::MovingRegion SegmentationCache::segment(const clip::FrameWindow& window, size_t key_frame) {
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
