#include "fbd/clip/depth_clip.h"

#include <cmath>

#include "fbd/core/error.h"

namespace fbd::clip {

DepthClip cut_depth_clip(const std::vector<float>& audio, double audio_t0_s, int rate_hz,
                         double t_video_s, double clip_s, double lead_s) {
  if (rate_hz <= 0) throw_input_error("depth clip", "sample rate must be > 0", "audio_rate_hz");
  if (!(clip_s > 0)) throw_input_error("depth clip", "length must be > 0", "depth_clip_s");
  if (!(lead_s >= 0)) throw_input_error("depth clip", "lead must be >= 0", "depth_lead_s");
  const int64_t len = std::llround(clip_s * rate_hz);
  const int32_t lead = static_cast<int32_t>(std::llround(lead_s * rate_hz));
  const int64_t start = std::llround((t_video_s - audio_t0_s) * rate_hz) - lead;
  DepthClip out;
  out.contact_sample = lead;
  out.samples.assign(static_cast<size_t>(len), 0.0f);
  for (int64_t n = 0; n < len; ++n) {
    const int64_t j = start + n;
    if (j >= 0 && j < static_cast<int64_t>(audio.size()))
      out.samples[static_cast<size_t>(n)] = audio[static_cast<size_t>(j)];
  }
  return out;
}

}  // namespace fbd::clip
