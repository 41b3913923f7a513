#pragma once
// Stage 4: the contact time at one frame rate. The window's frames are
// thinned to the rate as a camera at that rate would have captured them; a
// low rate with too few frames on a side of the prior's span decodes and
// segments a wider window; the video event stage (vision) then times every
// contact it sees and the prior picks the collision's.
#include <map>
#include <string>
#include <vector>

#include "fbd/clip/contact_prior.h"
#include "fbd/clip/event_choice.h"
#include "fbd/clip/frame_window.h"
#include "fbd/clip/mask_source.h"
#include "fbd/io/media_reader.h"
#include "fbd/vision/video_events.h"

namespace fbd::clip {

struct ContactTimingOptions {
  vision::VideoEventOptions events;
  // A rate with fewer frames than this on a side of the prior's span
  // searches a window that holds them (0: the given window only).
  int side_frames = 8;
  // CoarseOptions::rest_noise_below under a known-distance prior, which
  // admits one instant and so none of the earlier changes of motion a lower
  // threshold lets through (the maximum-distance prior takes them).
  int known_distance_rest_noise_below = 12;
};

struct RateTiming {
  int fps = 0;                      // the rate timed (the source's, rounded, when asked for 0)
  std::vector<int> kept;            // the rate's frames: indices into the given window
  vision::VideoEventResult result;  // every detection, or the reason for none
  // For each frame the event search saw, its index among `kept` (−1: a frame
  // of the wider window outside the given one).
  std::vector<int> searched_to_kept;
  bool widened = false;
  EventChoice choice;

  const vision::VideoEvent* event() const {
    return choice.found() ? &result.events[static_cast<size_t>(choice.index)] : nullptr;
  }
  // The event's frames before and after the contact as indices into `kept`.
  int kept_frame_before() const;
  int kept_frame_after() const;
};

// The wider windows the rates of one window decoded, thinned and segmented,
// kept so that another body of the same window is timed on them without
// decoding and segmenting them again.
struct WiderWindows {
  struct Entry {
    FrameWindow frames;
    vision::MovingRegion region;  // every body of it
  };
  std::map<int, Entry> by_fps;
};

// `masks` are `window`'s (same order), those of the mask source's body
// `body` (vision::body_of); `fps` <= 0 times the source rate. `reader` is
// read again only to widen, where the wider window's segmentation gives the
// same body: its fastest for body 0, else the one nearest `masks`' union box;
// with `wider`, a rate's wider window is taken from there when it holds one,
// and put there when not.
RateTiming time_contact_at_rate(io::MediaReader& reader, const FrameWindow& window,
                                const vision::MovingRegion& masks, int fps,
                                const ContactPrior& prior, const MaskSource& mask_source,
                                vision::OpticalFlow& flow, const ContactTimingOptions& options,
                                size_t body = 0, WiderWindows* wider = nullptr);

}  // namespace fbd::clip
