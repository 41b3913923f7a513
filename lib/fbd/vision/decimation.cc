#include "fbd/vision/decimation.h"

#include <cmath>

namespace fbd::vision {

std::vector<size_t> decimate_frames(const std::vector<double>& t_s, double target_fps,
                                    size_t phase) {
  std::vector<size_t> out;
  if (t_s.empty() || phase >= t_s.size() || target_fps <= 0) return out;
  const double period = 1.0 / target_fps;
  // Next wanted time advances by exact multiples of the period from the first
  // kept frame, so rounding never accumulates; the kept frame is the first one
  // at or after (wanted − half a source period).
  const double t0 = t_s[phase];
  out.push_back(phase);
  int64_t k = 1;
  for (size_t i = phase + 1; i < t_s.size(); ++i) {
    const double wanted = t0 + static_cast<double>(k) * period;
    const double half_gap = 0.5 * (t_s[i] - t_s[i - 1]);
    if (t_s[i] >= wanted - half_gap) {
      out.push_back(i);
      // Skip wanted times already passed (dropped frames in the source).
      k = static_cast<int64_t>(std::floor((t_s[i] - t0) / period + 0.5)) + 1;
    }
  }
  return out;
}

}  // namespace fbd::vision
