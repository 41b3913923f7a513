#include "fbd/sim/impact_sound.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "fbd/core/error.h"
#include "fbd/core/math_constants.h"

namespace fbd::sim {
namespace {

constexpr double kMaxAutoDurationS = 2.0;
constexpr double kMinAutoDurationS = 0.05;

// Acoustic character of one material, for the reference object (0.1 m,
// 0.2 kg, 3 m/s). Loss factor eta sets each mode's decay as 1 / (pi f eta).
struct MaterialSound {
  double fundamental_hz;
  std::vector<double> ratios;
  std::vector<double> amplitudes;
  double loss_factor;
  double contact_s;
  double pulse_exponent;
  double peak_amplitude;
  double noise_level;
  double noise_duration_s;
  double noise_brightness;
};

const MaterialSound& material_sound(Material m) {
  // Metal uses the free-free bar overtone series; the others are looser,
  // inharmonic series. Balls and foam get long, flat-starting force pulses.
  static const MaterialSound kWood{900,
                                   {1, 2.32, 3.9, 5.6, 7.8, 10.3},
                                   {1, 0.8, 0.6, 0.45, 0.3, 0.2},
                                   0.025,
                                   0.0003,
                                   1.0,
                                   0.35,
                                   0.25,
                                   0.001,
                                   0.9};
  static const MaterialSound kMetal{1400,
                                    {1, 2.756, 5.404, 8.933, 13.34},
                                    {1, 0.9, 0.7, 0.5, 0.35},
                                    0.0015,
                                    0.00015,
                                    1.0,
                                    0.4,
                                    0.15,
                                    0.0008,
                                    1.0};
  static const MaterialSound kFoam{350,  {1, 2.1, 3.5}, {1, 0.4, 0.15}, 0.25, 0.008, 2.5,
                                   0.05, 0.1,           0.006,          0.3};
  static const MaterialSound kRubber{
      250, {1, 1.9, 3.1, 4.6}, {1, 0.6, 0.35, 0.2}, 0.06, 0.006, 2.5, 0.15, 0.05, 0.004, 0.5};
  static const MaterialSound kPlastic{
      700, {1, 2.4, 4.1, 6.3}, {1, 0.6, 0.4, 0.25}, 0.04, 0.003, 2.5, 0.2, 0.1, 0.002, 0.7};
  static const MaterialSound kPaper{
      500, {1, 1.7, 2.6, 3.9, 5.5}, {1, 0.7, 0.5, 0.35, 0.2}, 0.12, 0.003, 1.5, 0.08, 0.5, 0.004,
      1.0};
  switch (m) {
    case Material::kWood:
      return kWood;
    case Material::kMetal:
      return kMetal;
    case Material::kFoam:
      return kFoam;
    case Material::kRubber:
      return kRubber;
    case Material::kPlastic:
      return kPlastic;
    case Material::kPaper:
      return kPaper;
  }
  return kWood;
}

void require_positive(double value, const char* field, const char* what) {
  if (!(value > 0) || !std::isfinite(value))
    throw_input_error(what, "must be a positive number, got " + std::to_string(value), field);
}

double lognormal(Rng& rng, double sigma) {
  std::normal_distribution<double> n(0.0, sigma);
  return std::exp(n(rng));
}

double auto_duration_s(const ModalRecipe& r) {
  double slowest = 0;
  for (const Mode& m : r.modes) slowest = std::max(slowest, m.decay_s);
  const double d = 6.91 * slowest + r.contact_duration_s + r.noise_duration_s;
  return std::clamp(d, kMinAutoDurationS, kMaxAutoDurationS);
}

// Jitters a surface's mode list so repeated strikes are not identical.
std::vector<Mode> jittered(const std::vector<Mode>& base, Rng& rng) {
  std::vector<Mode> out = base;
  for (Mode& m : out) {
    m.frequency_hz *= lognormal(rng, 0.03);
    m.decay_s *= lognormal(rng, 0.15);
    m.amplitude *= uniform(rng, 0.6, 1.4);
  }
  return out;
}

}  // namespace

SourceSignal synthesize_modal(const ModalRecipe& r, Rng& rng, int sample_rate_hz) {
  if (sample_rate_hz <= 0)
    throw_input_error("synthesize_modal", "sample rate must be positive", "sample_rate_hz");
  require_positive(r.duration_s, "duration_s", "synthesize_modal");
  require_positive(r.contact_duration_s, "contact_duration_s", "synthesize_modal");
  if (r.pre_roll_s < 0) throw_input_error("synthesize_modal", "must be >= 0", "pre_roll_s");
  const double fs = sample_rate_hz;
  const size_t n_pre = static_cast<size_t>(std::lround(r.pre_roll_s * fs));
  const size_t n_body = std::max<size_t>(1, static_cast<size_t>(std::lround(r.duration_s * fs)));
  const size_t n_total = n_pre + n_body;

  // Force pulse F(t) = sin^p(pi t / T) sampled at t = n / fs from the contact
  // instant, scaled to unit impulse so a short pulse drives every mode equally.
  const size_t n_contact =
      std::max<size_t>(2, static_cast<size_t>(std::lround(r.contact_duration_s * fs)));
  std::vector<double> force(n_contact + 1, 0.0);
  double area = 0;
  for (size_t n = 0; n <= n_contact; ++n) {
    // Clamp: rounding can push sin slightly below zero at the pulse end.
    const double s = std::max(0.0, std::sin(kPi * static_cast<double>(n) / n_contact));
    force[n] = std::pow(s, r.pulse_exponent);
    area += force[n];
  }
  for (double& f : force) f /= area;

  // Each mode is a two-pole resonator (displacement r^n sin(wn) for a unit
  // impulse); its first difference, the modal velocity, is what radiates. The
  // velocity has no DC response, so a slow push does not leave a bump.
  std::vector<double> body(n_body, 0.0);
  for (const Mode& m : r.modes) {
    if (m.frequency_hz <= 0 || m.frequency_hz >= 0.45 * fs || m.decay_s <= 0) continue;
    const double w = 2 * kPi * m.frequency_hz / fs;
    const double radius = std::exp(-1.0 / (m.decay_s * fs));
    const double a1 = 2 * radius * std::cos(w), a2 = -radius * radius;
    const double b1 = std::sin(w);
    const double gain = m.amplitude / (2 * std::sin(w / 2));
    double x1 = 0, x2 = 0, prev_x = 0, prev_in = 0;
    for (size_t n = 0; n < n_body; ++n) {
      const double x = a1 * x1 + a2 * x2 + b1 * prev_in;
      prev_in = n < force.size() ? force[n] : 0.0;
      x2 = x1;
      x1 = x;
      body[n] += gain * (x - prev_x);
      prev_x = x;
      // Stop once the mode has decayed far below float resolution.
      if (n > force.size() && std::abs(x) + std::abs(x2) < 1e-12 * std::abs(gain) + 1e-30) break;
    }
  }
  double peak = 0;
  for (double v : body) peak = std::max(peak, std::abs(v));
  if (peak > 0)
    for (double& v : body) v *= r.peak_amplitude / peak;

  // Contact noise: filtered white noise that rises like the force and then
  // dies away quickly.
  if (r.noise_level > 0 && r.noise_duration_s > 0) {
    const double t_rise = r.contact_duration_s / 2;
    const double tau = r.noise_duration_s / 3;
    const size_t n_noise =
        std::min(n_body, static_cast<size_t>(std::ceil((t_rise + r.noise_duration_s) * fs)));
    const double b = std::clamp(r.noise_brightness, 0.0, 1.0);
    // One-pole low-pass from ~500 Hz (b = 0) to open (b = 1).
    const double cutoff_hz = 500.0 * std::pow(0.45 * fs / 500.0, b);
    const double alpha = b >= 1.0 ? 1.0 : 1.0 - std::exp(-2 * kPi * cutoff_hz / fs);
    std::normal_distribution<double> gauss(0.0, 1.0);
    std::vector<double> noise(n_noise, 0.0);
    double lp = 0, noise_peak = 0;
    for (size_t n = 1; n < n_noise; ++n) {
      const double t = n / fs;
      lp += alpha * (gauss(rng) - lp);
      const double env = t < t_rise
                             ? std::pow(std::sin(kPi * t / r.contact_duration_s), r.pulse_exponent)
                             : std::exp(-(t - t_rise) / tau);
      noise[n] = lp * env;
      noise_peak = std::max(noise_peak, std::abs(noise[n]));
    }
    if (noise_peak > 0) {
      const double scale = r.noise_level * r.peak_amplitude / noise_peak;
      for (size_t n = 0; n < n_noise; ++n) body[n] += noise[n] * scale;
    }
  }

  SourceSignal out;
  out.sample_rate_hz = sample_rate_hz;
  out.contact_index = n_pre;
  out.samples.assign(n_total, 0.0f);
  for (size_t n = 0; n < n_body; ++n) out.samples[n_pre + n] = static_cast<float>(body[n]);
  return out;
}

ModalRecipe impact_recipe(const ImpactParams& p, Rng& rng) {
  require_positive(p.size_m, "size_m", "impact");
  require_positive(p.mass_kg, "mass_kg", "impact");
  require_positive(p.speed_mps, "speed_mps", "impact");
  const MaterialSound& s = material_sound(p.material);
  const double size_scale = 0.1 / p.size_m;
  const double speed_ratio = p.speed_mps / 3.0;
  const double mass_ratio = p.mass_kg / 0.2;
  const double eta = s.loss_factor * lognormal(rng, 0.15);

  ModalRecipe r;
  for (size_t k = 0; k < s.ratios.size(); ++k) {
    Mode m;
    m.frequency_hz = s.fundamental_hz * s.ratios[k] * size_scale * lognormal(rng, 0.03);
    m.frequency_hz = std::max(m.frequency_hz, 40.0);
    m.decay_s = 1.0 / (kPi * m.frequency_hz * eta);
    m.amplitude = s.amplitudes[k] * uniform(rng, 0.6, 1.4);
    r.modes.push_back(m);
  }
  // Hertz contact: duration grows with mass, shrinks slowly with speed and size.
  r.contact_duration_s =
      std::clamp(s.contact_s * std::pow(mass_ratio, 0.4) * std::pow(speed_ratio, -0.2) *
                     std::pow(size_scale, 0.2) * lognormal(rng, 0.1),
                 5e-5, 0.02);
  r.pulse_exponent = s.pulse_exponent;
  r.peak_amplitude = s.peak_amplitude * std::pow(speed_ratio, 1.2) * std::pow(mass_ratio, 0.4) *
                     lognormal(rng, 0.15);
  r.noise_level = s.noise_level * uniform(rng, 0.7, 1.3);
  r.noise_duration_s = s.noise_duration_s;
  r.noise_brightness = s.noise_brightness;
  r.duration_s = p.duration_s > 0 ? p.duration_s : auto_duration_s(r);
  return r;
}

SourceSignal synthesize_impact(const ImpactParams& p, Rng& rng) {
  const ModalRecipe r = impact_recipe(p, rng);
  return synthesize_modal(r, rng, p.sample_rate_hz);
}

SourceSignal synthesize_footstep(const FootstepParams& p, Rng& rng) {
  require_positive(p.body_mass_kg, "body_mass_kg", "footstep");
  require_positive(p.heel_speed_mps, "heel_speed_mps", "footstep");
  // Floors are heavily damped; a wooden floor rings a little longer and lower.
  static const std::vector<Mode> kConcrete{
      {120, 0.008, 1.0}, {260, 0.005, 0.7}, {540, 0.003, 0.4}, {1100, 0.002, 0.2}};
  static const std::vector<Mode> kWoodFloor{{90, 0.025, 1.0},
                                            {210, 0.018, 0.8},
                                            {450, 0.012, 0.5},
                                            {900, 0.008, 0.3},
                                            {1700, 0.005, 0.15}};
  const double speed_ratio = p.heel_speed_mps / 0.6;
  const double mass_ratio = p.body_mass_kg / 70.0;
  ModalRecipe r;
  r.modes = jittered(p.surface == StrikeSurface::kConcrete ? kConcrete : kWoodFloor, rng);
  r.contact_duration_s =
      0.008 * std::pow(mass_ratio, 0.4) * std::pow(speed_ratio, -0.2) * lognormal(rng, 0.15);
  r.pulse_exponent = 2.0;
  r.peak_amplitude =
      0.04 * std::pow(speed_ratio, 1.2) * std::pow(mass_ratio, 0.4) * lognormal(rng, 0.2);
  r.noise_level = 0.6 * uniform(rng, 0.6, 1.4);  // sole scuff
  r.noise_duration_s = 0.015;
  r.noise_brightness = 0.6;
  r.duration_s = std::clamp(auto_duration_s(r), 0.08, kMaxAutoDurationS);
  return synthesize_modal(r, rng, p.sample_rate_hz);
}

SourceSignal synthesize_hammer_strike(const HammerStrikeParams& p, Rng& rng) {
  require_positive(p.head_mass_kg, "head_mass_kg", "hammer");
  require_positive(p.speed_mps, "speed_mps", "hammer");
  // The steel head rings briefly (the handle damps it); the surface adds its own.
  static const std::vector<Mode> kHead{{3200, 0.04, 0.5}, {7400, 0.025, 0.35}, {11800, 0.015, 0.2}};
  static const std::vector<Mode> kBoard{
      {350, 0.03, 1.0}, {820, 0.02, 0.8}, {1500, 0.015, 0.6}, {2600, 0.01, 0.4}};
  static const std::vector<Mode> kSlab{{1800, 0.006, 0.6}, {4200, 0.004, 0.4}};
  const bool wood = p.surface == StrikeSurface::kWood;
  std::vector<Mode> modes = kHead;
  const std::vector<Mode>& surface = wood ? kBoard : kSlab;
  modes.insert(modes.end(), surface.begin(), surface.end());
  const double speed_ratio = p.speed_mps / 5.0;
  const double mass_ratio = p.head_mass_kg / 0.5;
  ModalRecipe r;
  r.modes = jittered(modes, rng);
  r.contact_duration_s = (wood ? 0.0004 : 0.00015) * std::pow(mass_ratio, 0.4) *
                         std::pow(speed_ratio, -0.2) * lognormal(rng, 0.1);
  r.pulse_exponent = 1.0;
  r.peak_amplitude =
      0.8 * std::pow(speed_ratio, 1.2) * std::pow(mass_ratio, 0.4) * lognormal(rng, 0.15);
  r.noise_level = (wood ? 0.2 : 0.5) * uniform(rng, 0.7, 1.3);  // concrete cracks
  r.noise_duration_s = wood ? 0.0015 : 0.003;
  r.noise_brightness = 1.0;
  r.duration_s = auto_duration_s(r);
  return synthesize_modal(r, rng, p.sample_rate_hz);
}

}  // namespace fbd::sim
