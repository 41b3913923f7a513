#pragma once
// fbd-measure --overlay: the recording again, with what the measurement saw
// drawn on it, for a person to check: the object's box while each impact is
// on screen, the contact frame (a red border), the frame of the sound's
// onset (a yellow one), the depth ± uncertainty with its method and rate,
// and the clip's time. The audio is kept, so the impact is heard.
#include <filesystem>

#include "fbd/infer/measure.h"

namespace fbd::infer {

struct OverlayOptions {
  int max_width_px = 1920;  // wider clips are scaled down to this width
  double before_s = 0.5;    // an impact is drawn from this long before its contact
  double after_s = 1.5;     // until this long after its sound
  int crf = 20;
};

// Re-decodes m.clip at its own frame times and writes H.264 (+ AAC) to
// `path` (.mp4 or .mov) through a temporary name; odd sizes get one black
// row or column (H.264 needs even ones). Throws fbd::Error (input) naming
// `path` when it cannot be written.
void write_overlay(const std::filesystem::path& path, const Measurement& m,
                   const OverlayOptions& options = {});

}  // namespace fbd::infer
