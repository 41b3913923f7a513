#pragma once
// The video event stage: frames with real timestamps and the object's mask or
// box in each → one contact time per collision, or a 'no event' result with
// its reason (never a made-up time). Independent of the dataset store.
#include <string>
#include <vector>

#include "fbd/vision/collision_window.h"
#include "fbd/vision/encoder_repeats.h"
#include "fbd/vision/motion_intersection.h"
#include "fbd/vision/object_registration.h"
#include "fbd/vision/object_track.h"
#include "fbd/vision/optical_flow.h"

namespace fbd::vision {

struct VideoEventOptions {
  FlowOptions flow;
  CoarseOptions coarse;
  FineOptions fine;
  // Both stages follow the object's registered image (object_registration.h)
  // instead of its mask's centroid wherever it matches: an automatic mask's
  // outline jitters by more than a far object moves between frames. Off
  // with `fine.masks_exact`.
  bool refine_positions = true;
  RegistrationOptions registration;
  // Frames in which the encoder copied the object from the frame before are
  // not positions (encoder_repeats.h).
  RepeatOptions repeats;
  // The fine stage leaves out the frames the encoder interpolated across the
  // contact (B-frames, reference_span.h) whose references lie at most this
  // far apart (0: never; never behind exact masks). Farther apart, the
  // paths fitted on either side bridge the gap left worse than the frames'
  // own pull costs (docs/video-events.md, measured on both generators).
  double max_interpolated_span_s = 0.04;
  // ... and where the body steps at most this far a frame into the contact.
  double max_interpolated_step_px = 1.0;
};

struct VideoEventResult {
  std::vector<VideoEvent> events;    // sorted by time
  std::string reason;                // set when events is empty
  std::vector<std::string> skipped;  // "frames e–s: reason" for windows the fine stage dropped
  // Frames left out because the encoder copied the object from the frame
  // before (encoder_repeats.h); events and notes still number every frame.
  std::vector<int> copied_frames;
  bool found() const { return !events.empty(); }
};

// When the object (centroid row) was seen in each frame: t_s + exposure/2 +
// readout·row/H. The coarse stage runs on these times, so a contact read out
// after a frame's row 0 but before the object's rows falls in the right window.
std::vector<double> object_sample_times(const std::vector<ObjectFrame>& frames,
                                        const std::vector<cv::Point2d>& positions,
                                        const std::vector<bool>& valid, const FineOptions& options);

// Throws fbd::Error (input) when frames are not in time order or differ in size.
VideoEventResult detect_video_events(const std::vector<ObjectFrame>& frames,
                                     const VideoEventOptions& options = {});

// Same with a flow backend made once by the caller (reuse across clips).
VideoEventResult detect_video_events(const std::vector<ObjectFrame>& frames, OpticalFlow& flow,
                                     const VideoEventOptions& options);

}  // namespace fbd::vision
