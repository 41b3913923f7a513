#pragma once
// Impact sound by modal synthesis: a contact force pulse drives a set of damped
// modes whose radiated pressure (modal acceleration) is summed, plus a short
// broadband contact noise burst. The force pulse starts at the contact instant,
// so nothing in the output precedes it. Samples are pressure at the 1 m
// reference distance in full-scale units (propagation scales them by 1/d).
#include <cstddef>
#include <vector>

#include "fbd/sim/material.h"
#include "fbd/sim/rng.h"

namespace fbd::sim {

inline constexpr int kSoundSampleRateHz = 48000;

// A dry source sound with the physical collision instant marked.
struct SourceSignal {
  std::vector<float> samples;
  int sample_rate_hz = kSoundSampleRateHz;
  // Index of the physical contact instant (t = 0 of the collision).
  size_t contact_index = 0;

  double contact_time_s() const {
    return sample_rate_hz > 0 ? static_cast<double>(contact_index) / sample_rate_hz : 0.0;
  }
};

struct Mode {
  double frequency_hz = 1000.0;
  double decay_s = 0.05;  // amplitude e-folding time (T60 = 6.91 * decay_s)
  double amplitude = 1.0;
};

// Everything the synthesiser needs; the presets below fill it in.
struct ModalRecipe {
  std::vector<Mode> modes;
  double contact_duration_s = 0.0005;
  // Force pulse sin^p(pi t / duration): p = 1 is a Hertz-like half sine,
  // larger p starts flatter so the sound builds up over the pulse.
  double pulse_exponent = 1.0;
  double peak_amplitude = 0.3;  // peak |pressure| at 1 m, full-scale units
  double noise_level = 0.1;     // contact noise peak relative to peak_amplitude
  double noise_duration_s = 0.001;
  double noise_brightness = 0.8;  // 0: low-passed rumble .. 1: white
  double duration_s = 0.5;        // samples after contact
  double pre_roll_s = 0.002;      // silence kept before contact
};

// Synthesises a recipe. Deterministic given the Rng state (only the noise burst
// draws from it). Throws fbd::Error (input) on a non-positive rate or duration.
SourceSignal synthesize_modal(const ModalRecipe& recipe, Rng& rng,
                              int sample_rate_hz = kSoundSampleRateHz);

// A dropped or thrown object hitting a floor.
struct ImpactParams {
  Material material = Material::kWood;
  double size_m = 0.1;     // characteristic length; mode frequencies scale as 1/size
  double mass_kg = 0.2;    // heavier: louder, longer contact
  double speed_mps = 3.0;  // normal impact speed: louder and brighter when faster
  int sample_rate_hz = kSoundSampleRateHz;
  double duration_s = 0.0;  // 0: until the slowest mode has decayed by 60 dB (capped)
};

// Per-material recipe with the object's natural variation drawn from the Rng
// (mode frequencies, amplitudes, loss). Throws fbd::Error (input) naming the
// field on a non-positive size, mass or speed.
ModalRecipe impact_recipe(const ImpactParams& params, Rng& rng);
SourceSignal synthesize_impact(const ImpactParams& params, Rng& rng);

enum class StrikeSurface { kWood, kConcrete };

// Heel strike of a walking person: soft shoe contact, a dull floor thump.
struct FootstepParams {
  StrikeSurface surface = StrikeSurface::kConcrete;
  double body_mass_kg = 70.0;
  double heel_speed_mps = 0.6;
  int sample_rate_hz = kSoundSampleRateHz;
};
SourceSignal synthesize_footstep(const FootstepParams& params, Rng& rng);

// Steel hammer head on a wooden board or concrete: very short contact, ringing
// head modes plus the struck surface.
struct HammerStrikeParams {
  StrikeSurface surface = StrikeSurface::kWood;
  double head_mass_kg = 0.5;
  double speed_mps = 5.0;
  int sample_rate_hz = kSoundSampleRateHz;
};
SourceSignal synthesize_hammer_strike(const HammerStrikeParams& params, Rng& rng);

}  // namespace fbd::sim
