#pragma once
// One recording's automatic segmentations, shared by the runs over it: the
// automatic masks of one run and MAVNet's region proposal of another
// segment the same windows, and segmentation is the chain's costliest step.
// Keyed on the window's frame times and key frame; kept until destroyed,
// so one cache serves one recording.
#include <cstdint>
#include <map>
#include <mutex>
#include <tuple>

#include "fbd/clip/mask_source.h"
#include "fbd/vision/moving_region.h"

namespace fbd::infer {

class SegmentationCache {
 public:
  explicit SegmentationCache(vision::MovingRegionOptions options = {}) : options_(options) {}
  vision::MovingRegion segment(const clip::FrameWindow& window, size_t key_frame);

 private:
  using Key = std::tuple<int64_t, int64_t, size_t, size_t>;  // first, last (µs), frames, key
  vision::MovingRegionOptions options_;
  std::mutex mutex_;
  std::map<Key, vision::MovingRegion> regions_;
};

// clip::AutomaticMasks through a cache.
class CachedAutomaticMasks : public clip::MaskSource {
 public:
  explicit CachedAutomaticMasks(std::shared_ptr<SegmentationCache> cache)
      : cache_(std::move(cache)) {}
  vision::MovingRegion masks(const clip::FrameWindow& window,
                             const clip::ContactPrior& prior) const override {
    return cache_->segment(window, window.nearest_frame(prior.t_key_s()));
  }
  std::string name() const override { return "automatic"; }

 private:
  std::shared_ptr<SegmentationCache> cache_;
};

}  // namespace fbd::infer
