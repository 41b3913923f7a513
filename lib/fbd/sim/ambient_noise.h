#pragma once
// Background noise for the microphone track: pink ambient hiss, gusty
// low-frequency wind, and babble (many voice-like band-limited modulated
// sources). Deterministic per Rng.
#include <cstddef>
#include <string>
#include <vector>

#include "fbd/sim/impact_sound.h"
#include "fbd/sim/rng.h"

namespace fbd::sim {

enum class NoiseType { kAmbient, kWind, kBabble };

std::string to_string(NoiseType type);
// Throws fbd::Error (input) naming the unknown type and the valid names.
NoiseType parse_noise_type(const std::string& name);

struct NoiseOptions {
  int sample_rate_hz = kSoundSampleRateHz;
  double wind_cutoff_hz = 150.0;   // wind energy sits below this
  double wind_gust_rate_hz = 0.5;  // how fast the gust envelope wanders
  double wind_gust_depth = 0.8;    // 0: steady .. 1: gusts down to near calm
  int babble_voices = 8;
  double babble_syllable_rate_hz = 4.0;
};

// `num_samples` of noise of the given type, scaled to unit RMS.
std::vector<float> generate_noise(NoiseType type, size_t num_samples, Rng& rng,
                                  const NoiseOptions& options = {});

// Adds noise with RMS level_dbfs (dB re full scale 1.0) to `mic`; returns the
// RMS added.
double add_noise_at_level(std::vector<float>& mic, NoiseType type, double level_dbfs, Rng& rng,
                          const NoiseOptions& options = {});

// Adds noise so that the mean power of mic[signal_begin, signal_end) (the part
// with the wanted sound, the whole track by default) over the noise power is
// snr_db. Returns the noise RMS. Throws fbd::Error (input) on an empty or
// silent signal range.
double add_noise_at_snr(std::vector<float>& mic, NoiseType type, double snr_db, Rng& rng,
                        const NoiseOptions& options = {}, size_t signal_begin = 0,
                        size_t signal_end = static_cast<size_t>(-1));

}  // namespace fbd::sim
