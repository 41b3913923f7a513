#pragma once
// Stage 5: which of the video stage's detections is the collision the sound
// came from. The prior says where it can lie; detections outside it are
// other motions, and are named rather than dropped without a word.
#include <string>
#include <vector>

#include "fbd/clip/contact_prior.h"
#include "fbd/vision/motion_intersection.h"

namespace fbd::clip {

struct EventChoice {
  int index = -1;      // into the detections; −1 when none is admitted
  int admitted = 0;    // detections the prior admits
  std::string reason;  // why none was chosen, or why the choice was not clear
  bool found() const { return index >= 0; }
};

// Known distance: the admitted detection nearest the expected time. Maximum
// distance: the admitted detection whose delay to the onset also explains
// most of the other detections (an onset of the recording one same delay
// after each), then the one of the best quality, then the latest (the
// nearest contact before its sound). The reason names the rejected
// detections' offsets.
EventChoice choose_event(const std::vector<vision::VideoEvent>& detections,
                         const ContactPrior& prior);

}  // namespace fbd::clip
