#include "fbd/audio/lowpass.h"

#include <cmath>
#include <string>

#include "fbd/core/error.h"

namespace fbd::audio {

std::vector<float> lowpass_butterworth(const std::vector<float>& samples, int sample_rate_hz,
                                       double cutoff_hz, int order) {
  if (sample_rate_hz <= 0)
    throw_input_error("low-pass filter", "sample rate must be positive", "sample_rate_hz");
  if (!(cutoff_hz > 0.0) || cutoff_hz >= 0.5 * sample_rate_hz)
    throw_input_error("low-pass filter",
                      "cutoff " + std::to_string(cutoff_hz) + " Hz must lie in (0, Nyquist)",
                      "lowpass_hz");
  if (order < 2 || order > 8 || order % 2 != 0)
    throw_input_error("low-pass filter", "order must be 2, 4, 6 or 8", "order");
  if (samples.empty()) return {};
  // Filtering x − x[0] and adding x[0] back is the filter's response to a
  // track that held x[0] forever before it: no start-up step.
  const double first = samples.front();
  std::vector<double> y(samples.size());
  for (size_t i = 0; i < samples.size(); ++i) y[i] = samples[i] - first;
  const double w0 = 2.0 * M_PI * cutoff_hz / sample_rate_hz;
  const double cw = std::cos(w0), sw = std::sin(w0);
  for (int s = 0; s < order / 2; ++s) {
    const double theta = M_PI * (2.0 * s + 1.0) / (2.0 * order);  // pole pair s
    const double alpha = sw * std::sin(theta);                    // sw / (2 Q)
    const double a0 = 1.0 + alpha;
    const double b0 = (1.0 - cw) / 2.0 / a0, b1 = (1.0 - cw) / a0, b2 = b0;
    const double a1 = -2.0 * cw / a0, a2 = (1.0 - alpha) / a0;
    double x1 = 0, x2 = 0, y1 = 0, y2 = 0;
    for (double& v : y) {
      const double out = b0 * v + b1 * x1 + b2 * x2 - a1 * y1 - a2 * y2;
      x2 = x1, x1 = v, y2 = y1, y1 = out;
      v = out;
    }
  }
  std::vector<float> out(y.size());
  for (size_t i = 0; i < y.size(); ++i) out[i] = static_cast<float>(y[i] + first);
  return out;
}

}  // namespace fbd::audio
