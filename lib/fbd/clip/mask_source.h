#pragma once
// Stage 3b: where the object's masks come from. Automatic segmentation
// today; hand-drawn boxes confine it; the correspondence network's masks
// will be another source. The contact timing reads masks only through this.
#include <memory>
#include <string>
#include <vector>

#include "fbd/clip/contact_prior.h"
#include "fbd/clip/frame_window.h"
#include "fbd/vision/moving_region.h"
#include "fbd/vision/object_box.h"

namespace fbd::clip {

class MaskSource {
 public:
  virtual ~MaskSource() = default;
  // The object in each frame of `window`. The prior says where the contact
  // lies (its key time: the object moves fastest just before it) and which
  // impact sound it made (a source that listens, like the correspondence
  // network, pairs the frames with that sound).
  virtual vision::MovingRegion masks(const FrameWindow& window, const ContactPrior& prior) const = 0;
  virtual std::string name() const = 0;
};

// Labels-free segmentation of the moving object (vision/moving_region.h).
class AutomaticMasks : public MaskSource {
 public:
  explicit AutomaticMasks(vision::MovingRegionOptions options = {}) : options_(options) {}
  vision::MovingRegion masks(const FrameWindow& window, const ContactPrior& prior) const override;
  std::string name() const override { return "automatic"; }

 private:
  vision::MovingRegionOptions options_;
};

// Another source's masks confined to hand-drawn boxes (sorted by time).
class BoxedMasks : public MaskSource {
 public:
  BoxedMasks(std::shared_ptr<const MaskSource> inner, std::vector<vision::ObjectBox> boxes);
  vision::MovingRegion masks(const FrameWindow& window, const ContactPrior& prior) const override;
  std::string name() const override { return "hand-drawn boxes"; }

 private:
  std::shared_ptr<const MaskSource> inner_;
  std::vector<vision::ObjectBox> boxes_;
};

}  // namespace fbd::clip
