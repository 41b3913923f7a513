#pragma once
// Synthetic test signals with known onsets, made from a seeded generator.
#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include "fbd/io/media.h"

namespace fbd::audio::testing {

inline constexpr int kRateHz = 48000;

// Gaussian white noise of RMS `rms` (Box-Muller over mt19937_64, which the
// standard fixes, so every platform draws the same samples).
inline std::vector<float> white_noise(size_t n, double rms, uint64_t seed) {
  std::mt19937_64 gen(seed);
  auto uniform = [&] { return (static_cast<double>(gen() >> 11) + 0.5) / 9007199254740992.0; };
  std::vector<float> out(n);
  for (size_t i = 0; i < n; ++i) {
    const double r = std::sqrt(-2.0 * std::log(uniform()));
    out[i] = static_cast<float>(rms * r * std::cos(2.0 * M_PI * uniform()));
  }
  return out;
}

// Adds a broadband impact at sample `at`: white noise decaying with time
// constant tau_s, scaled so its first 2 ms have mean power `power`.
inline void add_click(std::vector<float>& x, size_t at, double power, double tau_s, uint64_t seed) {
  const size_t n = static_cast<size_t>(0.2 * kRateHz);
  const std::vector<float> burst = white_noise(n, 1.0, seed);
  double first_power = 0;
  const size_t head = static_cast<size_t>(0.002 * kRateHz);
  std::vector<double> shaped(n);
  for (size_t i = 0; i < n; ++i) {
    shaped[i] = burst[i] * std::exp(-static_cast<double>(i) / (tau_s * kRateHz));
    if (i < head) first_power += shaped[i] * shaped[i] / head;
  }
  const double gain = std::sqrt(power / first_power);
  for (size_t i = 0; i < n && at + i < x.size(); ++i)
    x[at + i] += static_cast<float>(gain * shaped[i]);
}

inline io::AudioTrack make_track(std::vector<float> samples, double t_start_s = 0.0) {
  io::AudioTrack t;
  t.samples = std::move(samples);
  t.sample_rate_hz = kRateHz;
  t.t_start_s = t_start_s;
  return t;
}

inline double db_to_power(double db) {
  return std::pow(10.0, db / 10.0);
}

}  // namespace fbd::audio::testing
