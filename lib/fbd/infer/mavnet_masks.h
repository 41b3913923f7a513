#pragma once
// The object's masks from the correspondence network (the study's MAVNet),
// as a clip::MaskSource, so the contact timing reads them like any other.
//  1. A region proposal: the labels-free moving region of the window gives
//     the square crop the network was trained on (the store's crops are cut
//     the same way, clip::crop_frames).
//  2. Correspondence, the study's pairing: each frame n with the audio from
//     its own time T(n) (the impact clip's length and lead), so the frames
//     whose audio holds the impact sound are the ones the network pairs. A
//     window where no frame pairs with the sound has no mask.
//  3. Masks: each frame with the window's impact clip (the training's valid
//     pairs), the network's mask resized back into the crop's box.
// Low rates time their contact in wider windows that hold most of the first
// window's frames again: one impact keeps the first window's crop, and a
// frame the network has scored for it is not scored again.
#include <map>
#include <memory>
#include <mutex>
#include <vector>

#include "fbd/clip/mask_source.h"
#include "fbd/infer/correspondence_net.h"
#include "fbd/infer/segmentation_cache.h"
#include "fbd/io/media.h"
#include "fbd/vision/moving_region.h"
#include "fbd/vision/optical_flow.h"

namespace fbd::infer {

struct MavnetMaskOptions {
  int crop_size = 128;                // the store's --crop-size: the crops it was trained on
  double impact_clip_s = 2.0 / 30.0;  // the store's --impact-clip-s
  double impact_lead_s = 0.01;        // the store's --impact-lead-s
  double pair_threshold = 0.5;        // a frame is paired above this probability
  vision::FlowOptions flow;
  vision::MovingRegionOptions proposal;
};

// What the network made of one window.
struct WindowCorrespondence {
  double t_onset_s = 0;
  std::vector<double> t_s;              // the window's frames
  std::vector<float> pair_probability;  // per frame, with its own audio
  int paired_frames = 0;                // above the threshold
  int mask_frames = 0;                  // frames with a non-empty mask
  cv::Rect box;                         // the crop (source pixels); empty: no proposal
  std::string reason;                   // why there is no mask
  double seconds = 0;                   // spent in this window (proposal included)
};

class MavnetMasks : public clip::MaskSource {
 public:
  // `track` must outlive this and be at the network's audio rate. The
  // proposals go through `segmentations` when given (shared with another
  // run over the same recording).
  MavnetMasks(std::shared_ptr<const CorrespondenceNet> net, const io::AudioTrack& track,
              MavnetMaskOptions options = {},
              std::shared_ptr<SegmentationCache> segmentations = nullptr);
  vision::MovingRegion masks(const clip::FrameWindow& window,
                             const clip::ContactPrior& prior) const override;
  std::string name() const override { return "mavnet"; }

  // Every window seen so far, in order (wider windows at low rates too).
  std::vector<WindowCorrespondence> log() const;
  void clear_log();

 private:
  std::shared_ptr<const CorrespondenceNet> net_;
  const io::AudioTrack& track_;
  MavnetMaskOptions options_;
  std::unique_ptr<vision::OpticalFlow> flow_;
  std::shared_ptr<SegmentationCache> segmentations_;
  struct FrameScore {
    float pair_probability = 0;
    cv::Mat mask;  // at the crop's size
  };
  struct ImpactCache {
    cv::Rect box;                          // empty: no proposal
    std::map<int64_t, FrameScore> frames;  // by frame time in µs
  };
  mutable std::mutex mutex_;
  mutable std::vector<WindowCorrespondence> log_;
  mutable std::mutex cache_mutex_;                // masks() is const; its cache is not
  mutable std::map<int64_t, ImpactCache> cache_;  // by onset time in µs
};

}  // namespace fbd::infer
