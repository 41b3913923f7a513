#include "fbd/audio/collision_labels.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "fbd/core/error.h"

namespace fbd::audio {
namespace {

void check_frame_times(const std::vector<double>& t) {
  for (size_t i = 0; i < t.size(); ++i) {
    if (!std::isfinite(t[i]))
      throw_input_error("frame times", "frame " + std::to_string(i) + " has no finite time",
                        "frame_times_s");
    if (i > 0 && !(t[i] > t[i - 1]))
      throw_input_error("frame times",
                        "frame " + std::to_string(i) + " is not later than the frame before",
                        "frame_times_s");
  }
}

}  // namespace

FrameWindow collision_window_of_frame(const std::vector<double>& t, size_t n) {
  if (n >= t.size())
    throw_input_error("frame times", "frame " + std::to_string(n) + " is past the last frame",
                      "frame_index");
  if (t.size() == 1) return {t[0], t[0]};
  const size_t last = t.size() - 1;
  const double before = n > 0 ? t[n - 1] : 2.0 * t[0] - t[1];
  const double after = n < last ? t[n + 1] : 2.0 * t[last] - t[last - 1];
  return {before, after};
}

std::vector<size_t> collision_frames(const std::vector<double>& t, double t_onset_s) {
  check_frame_times(t);
  std::vector<size_t> frames;
  if (t.empty() || !std::isfinite(t_onset_s)) return frames;
  // Windows are ordered, so only frames near the onset's position can match.
  const size_t pos =
      static_cast<size_t>(std::lower_bound(t.begin(), t.end(), t_onset_s) - t.begin());
  const size_t lo = pos >= 2 ? pos - 2 : 0;
  const size_t hi = std::min(t.size(), pos + 2);
  for (size_t n = lo; n < hi; ++n) {
    const FrameWindow w = collision_window_of_frame(t, n);
    if (t_onset_s >= w.t_begin_s && t_onset_s <= w.t_end_s) frames.push_back(n);
  }
  return frames;
}

std::vector<uint8_t> collision_frame_labels(const std::vector<double>& t,
                                            const std::vector<double>& onset_times_s) {
  check_frame_times(t);
  std::vector<uint8_t> labels(t.size(), 0);
  for (double onset : onset_times_s)
    for (size_t n : collision_frames(t, onset)) labels[n] = 1;
  return labels;
}

std::vector<uint8_t> collision_frame_labels(const FrameTimeline& frames,
                                            const std::vector<double>& onset_times_s) {
  return collision_frame_labels(frames.times_s(), onset_times_s);
}

}  // namespace fbd::audio
