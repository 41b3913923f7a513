#include "fbd/sim/ambient_noise.h"

#include <algorithm>
#include <cmath>

#include "fbd/core/error.h"
#include "fbd/core/math_constants.h"

namespace fbd::sim {
namespace {

double one_pole_alpha(double cutoff_hz, double fs) {
  return 1.0 - std::exp(-2 * kPi * std::min(cutoff_hz, 0.45 * fs) / fs);
}

void normalize_rms(std::vector<double>& x) {
  if (x.empty()) return;
  double mean = 0;
  for (double v : x) mean += v;
  mean /= static_cast<double>(x.size());
  double power = 0;
  for (double& v : x) {
    v -= mean;
    power += v * v;
  }
  const double rms = std::sqrt(power / static_cast<double>(x.size()));
  if (rms > 0)
    for (double& v : x) v /= rms;
}

// Octave-spaced one-pole low-passes of white noise, each weighted by
// 1/sqrt(corner): between corners their sum falls as 1/f.
std::vector<double> pink(size_t n, double fs, Rng& rng) {
  std::vector<double> corners;
  for (double f = 10.0; f < 0.45 * fs; f *= 2) corners.push_back(f);
  std::vector<double> state(corners.size(), 0.0), alpha(corners.size()), weight(corners.size());
  for (size_t i = 0; i < corners.size(); ++i) {
    alpha[i] = one_pole_alpha(corners[i], fs);
    // Every band has the same density below its corner, so this weight makes
    // the density at f fall as 1/f (the bands above f sum like 1/f, as do the
    // roll-offs of those below).
    weight[i] = 1.0 / std::sqrt(corners[i]);
  }
  std::normal_distribution<double> gauss(0.0, 1.0);
  std::vector<double> out(n, 0.0);
  for (size_t t = 0; t < n; ++t) {
    double acc = 0;
    for (size_t i = 0; i < corners.size(); ++i) {
      state[i] += alpha[i] * (gauss(rng) - state[i]);
      acc += weight[i] * state[i];
    }
    out[t] = acc;
  }
  return out;
}

// Smooth random process with unit standard deviation, varying at ~rate_hz.
std::vector<double> slow_wander(size_t n, double rate_hz, double fs, Rng& rng) {
  std::normal_distribution<double> gauss(0.0, 1.0);
  const double a = one_pole_alpha(rate_hz, fs);
  std::vector<double> out(n);
  double s1 = gauss(rng), s2 = s1;
  for (size_t t = 0; t < n; ++t) {
    s1 += a * (gauss(rng) - s1);
    s2 += a * (s1 - s2);
    out[t] = s2;
  }
  normalize_rms(out);
  return out;
}

std::vector<double> wind(size_t n, double fs, const NoiseOptions& o, Rng& rng) {
  std::normal_distribution<double> gauss(0.0, 1.0);
  const double a = one_pole_alpha(o.wind_cutoff_hz, fs);
  std::vector<double> rumble(n);
  double s1 = 0, s2 = 0;
  for (size_t t = 0; t < n; ++t) {
    s1 += a * (gauss(rng) - s1);
    s2 += a * (s1 - s2);
    rumble[t] = s2;
  }
  normalize_rms(rumble);
  const std::vector<double> gust = slow_wander(n, o.wind_gust_rate_hz, fs, rng);
  const double depth = std::clamp(o.wind_gust_depth, 0.0, 1.0);
  for (size_t t = 0; t < n; ++t) {
    // Log-normal gusts: mostly moderate, now and then a strong blow.
    const double env = (1 - depth) + depth * std::exp(0.9 * gust[t] - 0.405);
    rumble[t] *= env;
  }
  return rumble;
}

// Constant-peak-gain two-pole band-pass.
struct Resonator {
  double a1 = 0, a2 = 0, b0 = 0, x1 = 0, x2 = 0, y1 = 0, y2 = 0;
  void tune(double f_hz, double bw_hz, double fs) {
    const double r = std::exp(-kPi * bw_hz / fs);
    a1 = -2 * r * std::cos(2 * kPi * f_hz / fs);
    a2 = r * r;
    b0 = (1 - r * r) / 2;
  }
  double step(double x) {
    const double y = b0 * (x - x2) - a1 * y1 - a2 * y2;
    x2 = x1;
    x1 = x;
    y2 = y1;
    y1 = y;
    return y;
  }
};

// One talker: a buzzy glottal source with some breath, through two formants
// that move every syllable, gated by a syllable envelope with pauses.
void add_voice(std::vector<double>& out, double fs, const NoiseOptions& o, Rng& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::normal_distribution<double> gauss(0.0, 1.0);
  const double f0_base = 90 + 160 * u(rng);
  const double gain = 0.5 + 0.5 * u(rng);
  Resonator f1, f2;
  double phase = u(rng), vibrato_phase = u(rng) * 2 * kPi;
  const double rate = std::max(0.5, o.babble_syllable_rate_hz);
  // Talkers start out of step: each is silent for a random part of a syllable.
  size_t syllable_start = 0;
  size_t syllable_end = static_cast<size_t>(u(rng) * fs / rate);
  bool voiced = false;
  for (size_t t = 0; t < out.size(); ++t) {
    if (t >= syllable_end) {
      syllable_start = t;
      syllable_end = t + static_cast<size_t>(fs / rate * (0.6 + 0.8 * u(rng)));
      voiced = u(rng) > 0.2;
      f1.tune(300 + 500 * u(rng), 90, fs);
      f2.tune(900 + 1600 * u(rng), 140, fs);
    }
    const double f0 = f0_base * (1 + 0.03 * std::sin(vibrato_phase));
    vibrato_phase += 2 * kPi * 5.0 / fs;
    phase += f0 / fs;
    if (phase >= 1) phase -= 1;
    const double source = (2 * phase - 1) + 0.3 * gauss(rng);
    const double shaped = f1.step(source) + 0.6 * f2.step(source);
    double env = 0;
    if (voiced) {
      const double x = static_cast<double>(t - syllable_start) /
                       static_cast<double>(syllable_end - syllable_start);
      env = std::sin(kPi * x) * std::sin(kPi * x);
    }
    out[t] += gain * env * shaped;
  }
}

std::vector<double> babble(size_t n, double fs, const NoiseOptions& o, Rng& rng) {
  std::vector<double> out(n, 0.0);
  for (int v = 0; v < std::max(1, o.babble_voices); ++v) add_voice(out, fs, o, rng);
  normalize_rms(out);
  return out;
}

}  // namespace

std::string to_string(NoiseType type) {
  switch (type) {
    case NoiseType::kAmbient:
      return "ambient";
    case NoiseType::kWind:
      return "wind";
    case NoiseType::kBabble:
      return "babble";
  }
  return "unknown";
}

NoiseType parse_noise_type(const std::string& name) {
  for (NoiseType t : {NoiseType::kAmbient, NoiseType::kWind, NoiseType::kBabble})
    if (to_string(t) == name) return t;
  throw_input_error(name, "unknown noise type (valid: ambient, wind, babble)", "noise");
}

std::vector<float> generate_noise(NoiseType type, size_t num_samples, Rng& rng,
                                  const NoiseOptions& o) {
  if (o.sample_rate_hz <= 0)
    throw_input_error("noise options", "must be positive", "sample_rate_hz");
  const double fs = o.sample_rate_hz;
  std::vector<double> x;
  switch (type) {
    case NoiseType::kAmbient:
      x = pink(num_samples, fs, rng);
      break;
    case NoiseType::kWind:
      x = wind(num_samples, fs, o, rng);
      break;
    case NoiseType::kBabble:
      x = babble(num_samples, fs, o, rng);
      break;
  }
  normalize_rms(x);
  return std::vector<float>(x.begin(), x.end());
}

double add_noise_at_level(std::vector<float>& mic, NoiseType type, double level_dbfs, Rng& rng,
                          const NoiseOptions& o) {
  const double rms = std::pow(10.0, level_dbfs / 20.0);
  const std::vector<float> noise = generate_noise(type, mic.size(), rng, o);
  for (size_t i = 0; i < mic.size(); ++i) mic[i] += static_cast<float>(rms * noise[i]);
  return rms;
}

double add_noise_at_snr(std::vector<float>& mic, NoiseType type, double snr_db, Rng& rng,
                        const NoiseOptions& o, size_t signal_begin, size_t signal_end) {
  signal_end = std::min(signal_end, mic.size());
  if (signal_begin >= signal_end)
    throw_input_error("add_noise_at_snr", "empty signal range", "signal_begin/signal_end");
  double power = 0;
  for (size_t i = signal_begin; i < signal_end; ++i) power += double(mic[i]) * mic[i];
  power /= static_cast<double>(signal_end - signal_begin);
  if (!(power > 0))
    throw_input_error("add_noise_at_snr", "signal range is silent, SNR undefined", "mic");
  const double level_dbfs = 10 * std::log10(power) - snr_db;
  return add_noise_at_level(mic, type, level_dbfs, rng, o);
}

}  // namespace fbd::sim
