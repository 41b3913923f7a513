#include "fbd/audio/quiet_band.h"

#include <algorithm>
#include <cmath>

#include "fbd/audio/highpass.h"
#include "fbd/core/error.h"

namespace fbd::audio {
namespace {

// Mean power of each frame of `y`.
std::vector<double> frame_powers(const std::vector<float>& y, size_t frame) {
  std::vector<double> p;
  for (size_t i = 0; i + frame <= y.size(); i += frame) {
    double s = 0;
    for (size_t k = i; k < i + frame; ++k) s += static_cast<double>(y[k]) * y[k];
    p.push_back(s / static_cast<double>(frame));
  }
  return p;
}

}  // namespace

double highpass_from_quiet_part(const std::vector<float>& samples, int rate,
                                const QuietBandOptions& o) {
  if (rate <= 0) throw_input_error("audio track", "sample rate must be positive", "sample_rate_hz");
  if (!(o.min_hz > 0) || !(o.max_hz >= o.min_hz) || !(o.max_hz < 0.5 * rate))
    throw_input_error("quiet band options", "needs 0 < min_hz <= max_hz < Nyquist",
                      "min_highpass_hz");
  if (!(o.frame_s > 0) || !(o.quiet_percentile > 0 && o.quiet_percentile <= 100))
    throw_input_error("quiet band options", "frame_s must be > 0, quiet_percentile in (0, 100]",
                      "frame_s");
  const size_t frame = static_cast<size_t>(std::max(1.0, std::round(o.frame_s * rate)));
  if (samples.size() < 3 * frame) return o.max_hz;

  // The quiet part: frames whose energy above max_hz is low (no impact there).
  const std::vector<double> high =
      frame_powers(highpass_butterworth(samples, rate, o.max_hz, o.order), frame);
  std::vector<double> sorted = high;
  const size_t q =
      std::min(sorted.size() - 1,
               static_cast<size_t>(std::floor(o.quiet_percentile / 100.0 * (sorted.size() - 1))));
  std::nth_element(sorted.begin(), sorted.begin() + static_cast<long>(q), sorted.end());
  const double level = sorted[q];
  std::vector<size_t> quiet;
  for (size_t k = 0; k < high.size(); ++k)
    if (high[k] <= level && high[k] > 0) quiet.push_back(k);
  if (quiet.size() < 3) return o.max_hz;  // digital silence: nothing to decide on

  // Per quiet frame, the noise a lower cutoff lets in, relative to the
  // max_hz filter's; the median, so a few frames of a low thump (quiet above
  // max_hz too) do not count as background.
  const double max_gain = std::pow(10.0, o.max_noise_gain_db / 10.0);
  double chosen = o.max_hz;
  for (double fc = o.max_hz / std::sqrt(2.0); fc >= o.min_hz * (1 - 1e-9); fc /= std::sqrt(2.0)) {
    const std::vector<double> p =
        frame_powers(highpass_butterworth(samples, rate, fc, o.order), frame);
    std::vector<double> gain;
    for (size_t k : quiet) gain.push_back(p[k] / high[k]);
    std::nth_element(gain.begin(), gain.begin() + static_cast<long>(gain.size() / 2), gain.end());
    if (gain[gain.size() / 2] > max_gain) break;  // the band below the last cutoff is noisy
    chosen = fc;
  }
  return chosen;
}

}  // namespace fbd::audio
