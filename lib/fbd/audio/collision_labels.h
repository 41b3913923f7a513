#pragma once
// Collision-frame labels (the study's audio-visual correspondence step):
// frame n is a collision frame when the audio window [T(n−1), T(n+1)] around
// it contains an impact onset. Frame times are real timestamps, so variable
// frame rates need no special case.
#include <cstdint>
#include <vector>

#include "fbd/core/time_base.h"

namespace fbd::audio {

// The audio window of frame n: [T(n−1), T(n+1)]. Before the first and after
// the last frame the neighbouring period is extended (T(−1) = 2T(0) − T(1),
// T(N) = 2T(N−1) − T(N−2)); a single frame's window is [T(0), T(0)].
struct FrameWindow {
  double t_begin_s = 0;
  double t_end_s = 0;
};
FrameWindow collision_window_of_frame(const std::vector<double>& frame_times_s, size_t n);

// 1 for every frame whose window holds at least one of the onsets, else 0.
// Onsets may be in any order and outside the frames. Throws fbd::Error (input)
// when frame times are not finite and strictly increasing.
std::vector<uint8_t> collision_frame_labels(const std::vector<double>& frame_times_s,
                                            const std::vector<double>& onset_times_s);
std::vector<uint8_t> collision_frame_labels(const FrameTimeline& frames,
                                            const std::vector<double>& onset_times_s);

// The collision frames of one onset, ascending (usually two; three when the
// onset falls exactly on a frame time).
std::vector<size_t> collision_frames(const std::vector<double>& frame_times_s, double t_onset_s);

}  // namespace fbd::audio
