#pragma once
// Sound propagation from a collision to the phone microphone: exact
// fractional delay d/v, spherical spreading, air absorption, one ground
// reflection, optional room reverberation; then the microphone's high-pass and
// clipping. Several sources mix into one track with add_source, and
// finish_microphone is applied once at the end.
#include <cstddef>
#include <vector>

#include "fbd/core/acoustics.h"
#include "fbd/sim/impact_sound.h"
#include "fbd/sim/rng.h"

namespace fbd::sim {

// Source samples are pressure at this distance; spreading is relative to it.
inline constexpr double kReferenceDistanceM = 1.0;
inline constexpr double kMinSourceDistanceM = 0.1;

// Pure-tone atmospheric absorption after ISO 9613-1, in dB per metre.
double air_absorption_db_per_m(double frequency_hz, double temperature_c,
                               double relative_humidity_pct, double pressure_kpa = 101.325);

struct PropagationConfig {
  int sample_rate_hz = kSoundSampleRateHz;  // must match the sources and the track
  double temperature_c = 20.0;
  double relative_humidity_pct = 50.0;
  double pressure_kpa = 101.325;

  bool spreading = true;  // gain kReferenceDistanceM / path length
  bool air_absorption = true;
  int air_filter_taps = 255;  // odd; linear-phase FIR, delay compensated

  bool ground_reflection = true;
  double source_height_m = 0.05;               // a collision on the floor
  double mic_height_m = 1.2;                   // a hand-held phone
  double ground_reflection_coefficient = 0.8;  // hard floor ~0.9, grass ~0.5

  bool reverb = false;  // switch on for indoor scenes
  double rt60_s = 0.6;
  // Distance at which the reverberant energy equals the direct energy.
  double reverb_critical_distance_m = 3.0;
  double reverb_predelay_s = 0.005;  // after the direct arrival
  double reverb_damping_hz = 5000;   // walls absorb highs: low-pass on the tail

  bool mic_highpass = true;
  double mic_highpass_hz = 80.0;  // 2nd-order Butterworth
  bool clipping = true;
  bool soft_clip = false;  // tanh knee instead of a hard limit
  double full_scale = 1.0;

  int fractional_delay_half_taps = 32;  // windowed-sinc half length
};

// Ground-truth timing of one source in the track.
struct SourceArrival {
  double direct_arrival_s = 0;     // t_contact + d / v
  double direct_gain = 0;          // spreading gain on the direct path
  double reflected_arrival_s = 0;  // 0 when the ground reflection is off
  double reflected_path_m = 0;
  double speed_of_sound_mps = 0;
};

// Mixes `source` into `mic` as heard from distance_m (direct path length),
// with the source's contact instant at t_contact_s on the track's clock.
// Whatever falls outside the track is dropped. Throws fbd::Error (input) on a
// sample-rate mismatch, a distance below kMinSourceDistanceM or a bad config.
SourceArrival add_source(std::vector<float>& mic, const SourceSignal& source, double t_contact_s,
                         double distance_m, const PropagationConfig& config, Rng& rng);

// The microphone itself: high-pass then clipping, as switched in `config`.
void finish_microphone(std::vector<float>& mic, const PropagationConfig& config);

}  // namespace fbd::sim
