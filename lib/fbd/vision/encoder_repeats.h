#pragma once
// Frames in which the encoder copied the object's pixels from the frame
// before. A slow body (a far ball bouncing with a small rebound, a few tenths
// of a pixel a frame) changes its macroblocks by less than the encoder's
// quantiser, so H.264 codes them as skipped: the decoded frames show the body
// frozen where it was, then a jump once the residual catches up. Read as
// positions, such a freeze at a contact bends both fitted motions towards
// the last frame before it, and the contact comes out early by up to the
// freeze's length. A copied frame says nothing about where the body went.
#include <vector>

#include "fbd/vision/object_track.h"

namespace fbd::vision {

struct RepeatOptions {
  // A run of copied frames up to this long, with a frame of new pixels after
  // it, is left out; a longer run, or one that lasts to the last frame, is a
  // body at rest and stays (0: nothing is left out).
  int max_run = 8;
  // Only where the body moved at least this far over the `motion_frames`
  // frames before the run and over as many after it (object_centroid: the
  // refined positions where set): the encoder also copies a body that has
  // come to rest, and one that stops dead at a contact moved only before.
  double min_motion_px = 0.3;
  int motion_frames = 3;
  int margin_px = 2;  // around the object's boxes in both frames
};

// Per frame: its pixels around the object are bit-identical to the frame
// before's (the object's box in either frame, grown by the margin), as
// only an encoder's copy makes them. The first frame is never a copy.
std::vector<bool> copied_frames(const std::vector<ObjectFrame>& frames, int margin_px = 2);

// The frames to leave out as positions: the copied frames of every run the
// options say is a freeze, not a rest. `valid[i]`: frames[i] has a position
// (object_in_view).
std::vector<bool> frozen_frames(const std::vector<ObjectFrame>& frames,
                                const std::vector<bool>& valid, const RepeatOptions& options = {});

}  // namespace fbd::vision
