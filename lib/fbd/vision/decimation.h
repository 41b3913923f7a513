#pragma once
// The study's frame-rate sweep without re-recording: a 240 fps sequence is
// thinned to 120/60/30 fps by keeping every k-th frame, chosen on the real
// timestamps so variable-rate sources thin correctly too.
#include <cstddef>
#include <vector>

namespace fbd::vision {

// Indices into `t_s` of the frames a camera at `target_fps` would have
// captured, starting from frame `phase`. Keeps every frame when the source is
// not faster than the target. Times must increase.
std::vector<size_t> decimate_frames(const std::vector<double>& t_s, double target_fps,
                                    size_t phase = 0);

}  // namespace fbd::vision
