#include "fbd/sim/propagation.h"

#include <algorithm>
#include <cmath>
#include <complex>
#include <string>

#include "fbd/core/error.h"
#include "fbd/core/math_constants.h"

namespace fbd::sim {
namespace {

using Complex = std::complex<double>;

// In-place iterative radix-2 FFT; size must be a power of two.
void fft(std::vector<Complex>& a, bool inverse) {
  const size_t n = a.size();
  for (size_t i = 1, j = 0; i < n; ++i) {
    size_t bit = n >> 1;
    for (; j & bit; bit >>= 1) j ^= bit;
    j ^= bit;
    if (i < j) std::swap(a[i], a[j]);
  }
  for (size_t len = 2; len <= n; len <<= 1) {
    const double angle = 2 * kPi / static_cast<double>(len) * (inverse ? 1 : -1);
    const Complex step(std::cos(angle), std::sin(angle));
    for (size_t i = 0; i < n; i += len) {
      Complex w(1, 0);
      for (size_t k = 0; k < len / 2; ++k) {
        const Complex u = a[i + k], v = a[i + k + len / 2] * w;
        a[i + k] = u + v;
        a[i + k + len / 2] = u - v;
        w *= step;
      }
    }
  }
  if (inverse)
    for (Complex& c : a) c /= static_cast<double>(n);
}

// Full linear convolution (length x + h - 1).
std::vector<double> convolve(const std::vector<double>& x, const std::vector<double>& h) {
  if (x.empty() || h.empty()) return {};
  const size_t out_len = x.size() + h.size() - 1;
  size_t n = 1;
  while (n < out_len) n <<= 1;
  std::vector<Complex> fx(n), fh(n);
  for (size_t i = 0; i < x.size(); ++i) fx[i] = x[i];
  for (size_t i = 0; i < h.size(); ++i) fh[i] = h[i];
  fft(fx, false);
  fft(fh, false);
  for (size_t i = 0; i < n; ++i) fx[i] *= fh[i];
  fft(fx, true);
  std::vector<double> out(out_len);
  for (size_t i = 0; i < out_len; ++i) out[i] = fx[i].real();
  return out;
}

// A signal with its contact instant at a (possibly shifted) index.
struct PathSignal {
  std::vector<double> samples;
  double contact_index = 0;
};

// Zero-phase FIR with the absorption of `path_m` metres of air, designed by
// frequency sampling; its centre tap is the contact, so timing is unchanged.
PathSignal absorb(const PathSignal& in, double path_m, const PropagationConfig& c) {
  const int taps = c.air_filter_taps;
  const int half = taps / 2;
  const double fs = c.sample_rate_hz;
  std::vector<double> gain(static_cast<size_t>(half) + 1);
  for (int k = 0; k <= half; ++k) {
    const double f = fs * k / taps;
    const double db =
        air_absorption_db_per_m(f, c.temperature_c, c.relative_humidity_pct, c.pressure_kpa) *
        path_m;
    gain[static_cast<size_t>(k)] = std::pow(10.0, -db / 20.0);
  }
  if (gain.back() > 0.9999) return in;  // below 0.001 dB everywhere
  std::vector<double> h(static_cast<size_t>(taps));
  for (int n = -half; n <= half; ++n) {
    double acc = gain[0];
    for (int k = 1; k <= half; ++k)
      acc += 2 * gain[static_cast<size_t>(k)] * std::cos(2 * kPi * k * n / taps);
    h[static_cast<size_t>(n + half)] = acc / taps;
  }
  PathSignal out;
  out.samples = convolve(in.samples, h);
  out.contact_index = in.contact_index + half;
  return out;
}

// Adds gain * s delayed so that s's contact index lands at output position
// `target_index` (fractional), by windowed-sinc interpolation.
void mix_delayed(std::vector<float>& mic, const PathSignal& s, double target_index, double gain,
                 int half_taps) {
  const double shift = target_index - s.contact_index;
  const double base = std::floor(shift);
  const double mu = shift - base;
  const auto n_shift = static_cast<long long>(base);
  // Kernel h[j] for j in [-L + 1, L]: y[m] = sum_j s[m - n_shift - j] h[j].
  std::vector<double> kernel(static_cast<size_t>(2 * half_taps));
  for (int j = -half_taps + 1; j <= half_taps; ++j) {
    const double x = j - mu;
    const double sinc = std::abs(x) < 1e-12 ? 1.0 : std::sin(kPi * x) / (kPi * x);
    const double w =
        0.42 + 0.5 * std::cos(kPi * x / half_taps) + 0.08 * std::cos(2 * kPi * x / half_taps);
    kernel[static_cast<size_t>(j + half_taps - 1)] = sinc * w;
  }
  const auto len = static_cast<long long>(s.samples.size());
  const auto mic_len = static_cast<long long>(mic.size());
  const long long m_lo = std::max(0LL, n_shift - half_taps + 1);
  const long long m_hi = std::min(mic_len - 1, n_shift + len - 1 + half_taps);
  for (long long m = m_lo; m <= m_hi; ++m) {
    double acc = 0;
    for (int j = -half_taps + 1; j <= half_taps; ++j) {
      const long long i = m - n_shift - j;
      if (i < 0 || i >= len) continue;
      acc += s.samples[static_cast<size_t>(i)] * kernel[static_cast<size_t>(j + half_taps - 1)];
    }
    mic[static_cast<size_t>(m)] += static_cast<float>(gain * acc);
  }
}

// Exponentially decaying, low-passed noise whose energy puts the reverberant
// field level equal to the direct level at the critical distance.
std::vector<double> reverb_tail(const PropagationConfig& c, Rng& rng) {
  const double fs = c.sample_rate_hz;
  const size_t n_pre = static_cast<size_t>(std::lround(c.reverb_predelay_s * fs));
  const size_t n_tail = static_cast<size_t>(std::ceil(std::min(c.rt60_s * 1.2, 4.0) * fs));
  std::vector<double> ir(n_pre + n_tail, 0.0);
  std::normal_distribution<double> gauss(0.0, 1.0);
  const double alpha = 1.0 - std::exp(-2 * kPi * std::min(c.reverb_damping_hz, 0.45 * fs) / fs);
  double lp = 0, energy = 0;
  for (size_t n = 0; n < n_tail; ++n) {
    lp += alpha * (gauss(rng) - lp);
    const double v = lp * std::exp(-6.9078 * (n / fs) / c.rt60_s);
    ir[n_pre + n] = v;
    energy += v * v;
  }
  const double target = kReferenceDistanceM / c.reverb_critical_distance_m;
  if (energy > 0)
    for (double& v : ir) v *= target / std::sqrt(energy);
  return ir;
}

void validate(const PropagationConfig& c) {
  const char* what = "propagation config";
  if (c.sample_rate_hz <= 0) throw_input_error(what, "must be positive", "sample_rate_hz");
  if (c.temperature_c <= -273.15) throw_input_error(what, "below absolute zero", "temperature_c");
  if (c.relative_humidity_pct < 0 || c.relative_humidity_pct > 100)
    throw_input_error(what, "must be in [0, 100]", "relative_humidity_pct");
  if (!(c.pressure_kpa > 0)) throw_input_error(what, "must be positive", "pressure_kpa");
  if (c.air_filter_taps < 3 || c.air_filter_taps % 2 == 0)
    throw_input_error(what, "must be odd and at least 3", "air_filter_taps");
  if (c.source_height_m < 0 || c.mic_height_m < 0)
    throw_input_error(what, "heights must be >= 0", "source_height_m/mic_height_m");
  if (std::abs(c.ground_reflection_coefficient) > 1)
    throw_input_error(what, "must be in [-1, 1]", "ground_reflection_coefficient");
  if (c.reverb && !(c.rt60_s > 0)) throw_input_error(what, "must be positive", "rt60_s");
  if (c.reverb && !(c.reverb_critical_distance_m > 0))
    throw_input_error(what, "must be positive", "reverb_critical_distance_m");
  if (c.reverb && c.reverb_predelay_s < 0)
    throw_input_error(what, "must be >= 0", "reverb_predelay_s");
  if (c.mic_highpass && !(c.mic_highpass_hz > 0 && c.mic_highpass_hz < 0.45 * c.sample_rate_hz))
    throw_input_error(what, "must be in (0, 0.45 fs)", "mic_highpass_hz");
  if (c.clipping && !(c.full_scale > 0)) throw_input_error(what, "must be positive", "full_scale");
  if (c.fractional_delay_half_taps < 2)
    throw_input_error(what, "must be at least 2", "fractional_delay_half_taps");
}

}  // namespace

double air_absorption_db_per_m(double f, double temperature_c, double rh_pct, double pressure_kpa) {
  const double t = temperature_c + 273.15;
  const double t_rel = t / 293.15;
  const double p_rel = pressure_kpa / 101.325;
  // Molar concentration of water vapour (%) from relative humidity.
  const double c_sat = -6.8346 * std::pow(273.16 / t, 1.261) + 4.6151;
  const double h = rh_pct * std::pow(10.0, c_sat) / p_rel;
  // Relaxation frequencies of oxygen and nitrogen.
  const double fr_o = p_rel * (24.0 + 4.04e4 * h * (0.02 + h) / (0.391 + h));
  const double fr_n = p_rel / std::sqrt(t_rel) *
                      (9.0 + 280.0 * h * std::exp(-4.170 * (std::cbrt(1.0 / t_rel) - 1.0)));
  const double f2 = f * f;
  const double classical = 1.84e-11 / p_rel * std::sqrt(t_rel);
  const double relax =
      std::pow(t_rel, -2.5) * (0.01275 * std::exp(-2239.1 / t) / (fr_o + f2 / fr_o) +
                               0.1068 * std::exp(-3352.0 / t) / (fr_n + f2 / fr_n));
  return 8.686 * f2 * (classical + relax);
}

SourceArrival add_source(std::vector<float>& mic, const SourceSignal& source, double t_contact_s,
                         double distance_m, const PropagationConfig& c, Rng& rng) {
  validate(c);
  if (source.sample_rate_hz != c.sample_rate_hz)
    throw_input_error("add_source",
                      "source rate " + std::to_string(source.sample_rate_hz) +
                          " Hz differs from the track rate " + std::to_string(c.sample_rate_hz) +
                          " Hz",
                      "sample_rate_hz");
  if (!(distance_m >= kMinSourceDistanceM) || !std::isfinite(distance_m))
    throw_input_error("add_source",
                      "distance must be at least 0.1 m, got " + std::to_string(distance_m),
                      "distance_m");
  if (!std::isfinite(t_contact_s))
    throw_input_error("add_source", "contact time must be finite", "t_contact_s");
  if (source.contact_index > source.samples.size())
    throw_input_error("add_source", "contact index lies beyond the samples", "contact_index");

  const double fs = c.sample_rate_hz;
  const double v = speed_of_sound_mps(c.temperature_c);
  SourceArrival arrival;
  arrival.speed_of_sound_mps = v;
  arrival.direct_arrival_s = t_contact_s + distance_m / v;

  PathSignal dry;
  dry.samples.assign(source.samples.begin(), source.samples.end());
  dry.contact_index = static_cast<double>(source.contact_index);

  auto render_path = [&](double path_m, double gain) {
    const PathSignal s = c.air_absorption ? absorb(dry, path_m, c) : dry;
    mix_delayed(mic, s, (t_contact_s + path_m / v) * fs, gain, c.fractional_delay_half_taps);
  };

  arrival.direct_gain = c.spreading ? kReferenceDistanceM / distance_m : 1.0;
  render_path(distance_m, arrival.direct_gain);

  if (c.ground_reflection && c.ground_reflection_coefficient != 0) {
    // Image source below the ground: same horizontal range, heights added.
    const double dh = c.source_height_m - c.mic_height_m;
    const double range2 = std::max(0.0, distance_m * distance_m - dh * dh);
    const double hh = c.source_height_m + c.mic_height_m;
    const double path_m = std::sqrt(range2 + hh * hh);
    arrival.reflected_path_m = path_m;
    arrival.reflected_arrival_s = t_contact_s + path_m / v;
    const double gain =
        c.ground_reflection_coefficient * (c.spreading ? kReferenceDistanceM / path_m : 1.0);
    render_path(path_m, gain);
  }

  if (c.reverb) {
    PathSignal wet;
    wet.samples = convolve(dry.samples, reverb_tail(c, rng));
    wet.contact_index = dry.contact_index;
    mix_delayed(mic, wet, arrival.direct_arrival_s * fs, 1.0, c.fractional_delay_half_taps);
  }
  return arrival;
}

void finish_microphone(std::vector<float>& mic, const PropagationConfig& c) {
  validate(c);
  if (c.mic_highpass) {
    // Second-order Butterworth high-pass by the bilinear transform.
    const double k = std::tan(kPi * c.mic_highpass_hz / c.sample_rate_hz);
    const double norm = 1.0 / (1.0 + std::sqrt(2.0) * k + k * k);
    const double b0 = norm, b1 = -2 * norm, b2 = norm;
    const double a1 = 2 * (k * k - 1) * norm, a2 = (1 - std::sqrt(2.0) * k + k * k) * norm;
    double x1 = 0, x2 = 0, y1 = 0, y2 = 0;
    for (float& s : mic) {
      const double x = s;
      const double y = b0 * x + b1 * x1 + b2 * x2 - a1 * y1 - a2 * y2;
      x2 = x1;
      x1 = x;
      y2 = y1;
      y1 = y;
      s = static_cast<float>(y);
    }
  }
  if (c.clipping) {
    const double fs = c.full_scale;
    for (float& s : mic) {
      s = c.soft_clip ? static_cast<float>(fs * std::tanh(s / fs))
                      : static_cast<float>(std::clamp(static_cast<double>(s), -fs, fs));
    }
  }
}

}  // namespace fbd::sim
