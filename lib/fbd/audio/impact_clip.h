#pragma once
// Fixed-length audio clips cut from a track on its own sample grid: the
// study's impact clip A_impact around an onset, and quiet clips (no impact)
// for the invalid audio-visual pairs.
#include <cstdint>
#include <vector>

#include "fbd/io/media.h"

namespace fbd::audio {

// Two 30 fps frame periods (66.7 ms): the study's A_impact length, long
// enough to hold an impact's onset and its first ringing.
inline constexpr double kImpactClipDurationS = 2.0 / 30.0;

struct ImpactClip {
  std::vector<float> samples;
  int sample_rate_hz = 0;
  double t_start_s = 0;      // time of samples[0] on the clip timeline, on the track's grid
  int64_t first_sample = 0;  // track index of samples[0]; negative when padded before the track
  int64_t valid_begin = 0;   // samples[valid_begin, valid_end) come from the track, the rest is 0
  int64_t valid_end = 0;

  double duration_s() const {
    return sample_rate_hz > 0 ? static_cast<double>(samples.size()) / sample_rate_hz : 0.0;
  }
};

// round(duration_s · rate) samples starting at the track sample nearest to
// t_start_s; zeros where the clip reaches past either end of the track.
// Throws fbd::Error (input) on a track without a sample rate or a duration <= 0.
ImpactClip extract_clip(const io::AudioTrack& track, double t_start_s, double duration_s);

struct ImpactClipOptions {
  double duration_s = kImpactClipDurationS;
  // Audio kept before the onset: the detected onset may be a little late for
  // a soft contact, and a model needs to see the background before it.
  double lead_s = 0.010;
};

// Start of the impact clip for an onset: t_onset_s − lead_s.
double impact_clip_start_s(double t_onset_s, const ImpactClipOptions& options = {});
ImpactClip extract_impact_clip(const io::AudioTrack& track, double t_onset_s,
                               const ImpactClipOptions& options = {});

// Up to `count` start times of clips of `duration_s` that lie inside the
// track and keep at least `min_gap_s` from every onset, i.e. no onset falls in
// [start − min_gap_s, start + duration_s + min_gap_s]. Starts are on the
// track's sample grid, one drawn per equal share of the allowed time (so they
// spread over the track), sorted, deterministic for a seed. Fewer (or none)
// come back when the track has no room. Throws fbd::Error (input) on a
// duration <= 0, a negative gap or count.
std::vector<double> sample_quiet_clips(const io::AudioTrack& track,
                                       const std::vector<double>& onset_times_s, int count,
                                       double duration_s, double min_gap_s, uint64_t seed);

}  // namespace fbd::audio
