#pragma once
// The whole chain for one recording: impacts in the audio → a contact prior
// per impact → the decoded window and the object's masks → the contact time
// at each frame rate. The builder runs it with a known distance; evaluation
// and the measuring command run it with only a largest plausible distance.
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "fbd/clip/contact_prior.h"
#include "fbd/clip/contact_timing.h"
#include "fbd/clip/frame_window.h"
#include "fbd/clip/impacts.h"
#include "fbd/clip/mask_source.h"
#include "fbd/io/media_reader.h"

namespace fbd::clip {

struct ClipChainOptions {
  ImpactOptions impacts;
  // Onsets given by hand replace the detected ones (still grouped).
  std::optional<std::vector<audio::ImpactOnset>> given_onsets;

  // The prior: a known distance with a gate, or else the largest plausible
  // distance with a slack for the onset detector's timing.
  std::optional<double> distance_m;
  double gate_s = 0.02;
  double max_distance_m = 80;
  double slack_s = 0.005;
  double speed_of_sound_mps = 343.2;

  double window_before_s = 0.15;  // decoded before the prior's earliest contact
  double window_after_s = 0.15;   // and after its latest
  // Before the window, one frame per spacing over this span, for the
  // segmentation's scene before the contact (vision/moving_region.h). Off
  // (0) by default until it helps on both sources (docs/roadmap.md).
  double earlier_span_s = 0;
  double earlier_spacing_s = 0.025;
  // A slow source (15 fps holds 4 frames in 0.3 s) widens each side to hold
  // timing.side_frames of its frames, so the contact has lines on both sides.
  int min_window_frames = 8;  // a window with fewer (a clip too short) is skipped, with a warning
  std::vector<int> fps;       // rates to time; empty: the source's own
  ContactTimingOptions timing;
};

struct ContactWindow {
  int group_index = 0;  // among the impact groups, skipped windows included
  ImpactGroup impact;
  ContactPrior prior;
  TimeSpan span;
  FrameWindow frames;
  // Of `frames`: the body whose contact was timed. The mask source's fastest
  // body, or, where no rate found a contact on it, the other body on which
  // the most rates did (`body` then says which of the source's other bodies).
  vision::MovingRegion masks;
  size_t body = 0;
  std::vector<RateTiming> rates;  // in the order of ClipChainOptions::fps
};

// Seconds spent in the chain's stages (the caller's audio read excluded).
struct ChainSeconds {
  double impacts = 0;  // finding the onsets in the audio
  double decode = 0;   // the windows' frames
  double masks = 0;    // the mask source
  double timing = 0;   // the contact time at every rate (its own decodes at other rates included)
};

struct ClipChainResult {
  std::vector<audio::ImpactOnset> onsets;  // every candidate
  int groups = 0;                          // impact groups, skipped windows included
  std::vector<ContactWindow> windows;
  // Skipped windows; detections the prior refused; windows timed on a body
  // other than the fastest.
  std::vector<std::string> warnings;
  ChainSeconds seconds;  // so far (a window handed over is counted)
};

ContactPrior make_prior(const ClipChainOptions& options, double t_onset_s);

// Throws fbd::Error (input) for bad options; a recording without impacts
// gives no windows and no error. With `on_window`, each window is handed
// over as soon as it is timed (with the result so far: onsets, groups and
// warnings) and not kept, so only one window's frames are in memory at a time.
ClipChainResult run_clip_chain(
    io::MediaReader& reader, const io::AudioTrack& track, const MaskSource& masks,
    vision::OpticalFlow& flow, const ClipChainOptions& options,
    const std::function<void(ContactWindow&&, const ClipChainResult&)>& on_window = {});

}  // namespace fbd::clip
