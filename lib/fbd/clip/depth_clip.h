#pragma once
// Stage 6: the depth regressor's input. The audio from `lead_s` before the
// video contact time, `clip_s` long, on the audio's own sample grid, and the
// index of the contact time in it (where the highlight channel is set). The
// builder cuts depth samples with it and inference will cut its input with
// it, so the two cannot disagree by a sample.
#include <cstdint>
#include <vector>

namespace fbd::clip {

struct DepthClip {
  std::vector<float> samples;  // zeros where the clip reaches outside the given audio
  int32_t contact_sample = 0;  // index of the video contact time in `samples`
};

// `audio` starts at `audio_t0_s` on the clip's timeline at `rate_hz`.
// Throws fbd::Error (input) for a rate or length <= 0 or a negative lead.
DepthClip cut_depth_clip(const std::vector<float>& audio, double audio_t0_s, int rate_hz,
                         double t_video_s, double clip_s, double lead_s);

}  // namespace fbd::clip
