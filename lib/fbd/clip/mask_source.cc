#include "fbd/clip/mask_source.h"

#include "fbd/core/error.h"

namespace fbd::clip {

vision::MovingRegion AutomaticMasks::masks(const FrameWindow& window,
                                           const ContactPrior& prior) const {
  const size_t key = window.nearest_frame(prior.t_key_s());
  // The scene up to two frames before the key frame (the body may already
  // cover its resting place in the frame just before the contact).
  std::vector<cv::Mat> before;
  if (key >= 2 && !window.earlier_t_s.empty()) before = window.frames_before(window.t_s[key - 1]);
  return vision::segment_moving_region(window.bgr, key, options_, before);
}

BoxedMasks::BoxedMasks(std::shared_ptr<const MaskSource> inner,
                       std::vector<vision::ObjectBox> boxes)
    : inner_(std::move(inner)), boxes_(std::move(boxes)) {
  if (!inner_) throw_internal_error("BoxedMasks", "needs a mask source to confine");
  if (boxes_.empty()) throw_input_error("boxes", "no box given for the clip");
}

vision::MovingRegion BoxedMasks::masks(const FrameWindow& window, const ContactPrior& prior) const {
  vision::MovingRegion region = inner_->masks(window, prior);
  region.other_bodies.clear();  // the boxes say which body it is
  if (!window.empty()) vision::confine_to_boxes(region, boxes_, window.t_s, window.bgr[0].size());
  return region;
}

}  // namespace fbd::clip
