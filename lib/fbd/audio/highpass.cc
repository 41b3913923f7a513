#include "fbd/audio/highpass.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <string>

#include "fbd/core/error.h"

namespace fbd::audio {

std::vector<float> highpass_butterworth(const std::vector<float>& samples, int sample_rate_hz,
                                        double cutoff_hz, int order) {
  if (sample_rate_hz <= 0)
    throw_input_error("high-pass filter", "sample rate must be positive", "sample_rate_hz");
  if (!(cutoff_hz > 0.0) || cutoff_hz >= 0.5 * sample_rate_hz)
    throw_input_error("high-pass filter",
                      "cutoff " + std::to_string(cutoff_hz) + " Hz must lie in (0, Nyquist)",
                      "highpass_hz");
  if (order < 2 || order > 8 || order % 2 != 0)
    throw_input_error("high-pass filter", "order must be 2, 4, 6 or 8", "order");

  if (samples.empty()) return {};
  // Odd reflection about the first sample, about three periods of the cutoff
  // long, stands in for the audio before the track: the filter then starts
  // settled instead of ringing on the track's abrupt start.
  const size_t n = samples.size();
  const size_t pad =
      std::min(n - 1, static_cast<size_t>(std::ceil(3.0 * sample_rate_hz / cutoff_hz)));
  const double first = samples.front();
  std::vector<double> y(pad + n);
  for (size_t j = 0; j < pad; ++j) y[j] = first - samples[pad - j];  // 2·first − x, less first
  for (size_t i = 0; i < n; ++i) y[pad + i] = samples[i] - first;

  const double w0 = 2.0 * M_PI * cutoff_hz / sample_rate_hz;
  const double cw = std::cos(w0), sw = std::sin(w0);
  const int sections = order / 2;
  for (int s = 0; s < sections; ++s) {
    // Butterworth pole pair s: Q = 1 / (2 sin(theta)), theta the pole angle from the real axis.
    const double theta = M_PI * (2.0 * s + 1.0) / (2.0 * order);
    const double q = 1.0 / (2.0 * std::sin(theta));
    const double alpha = sw / (2.0 * q);
    const double a0 = 1.0 + alpha;
    const double b0 = (1.0 + cw) / 2.0 / a0, b1 = -(1.0 + cw) / a0, b2 = b0;
    const double a1 = -2.0 * cw / a0, a2 = (1.0 - alpha) / a0;
    double x1 = 0, x2 = 0, y1 = 0, y2 = 0;  // direct form I state
    for (double& v : y) {
      const double out = b0 * v + b1 * x1 + b2 * x2 - a1 * y1 - a2 * y2;
      x2 = x1;
      x1 = v;
      y2 = y1;
      y1 = out;
      v = out;
    }
  }
  return std::vector<float>(y.begin() + static_cast<std::ptrdiff_t>(pad), y.end());
}

}  // namespace fbd::audio
