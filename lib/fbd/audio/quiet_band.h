#pragma once
// The onset detector's high-pass, chosen from the recording's own quiet
// part. Soft impacts and heel strikes put most of their energy below 200 Hz,
// where wind, rumble and mains hum also live. Where the background has
// little energy down there, a lower cutoff lets those thumps in for almost
// nothing; where it has much, the cutoff stays high. Decided from the audio
// alone (no distance, no video).
#include <vector>

namespace fbd::audio {

struct QuietBandOptions {
  double max_hz = 200.0;  // the cutoff when the low band is noisy (and the highest tried)
  double min_hz = 35.0;   // the lowest cutoff tried (half-octave steps down from max_hz)
  // A lower cutoff is taken while it raises the quiet part's noise power,
  // as the detector sees it, by at most this much over the max_hz filter's
  // (the median over the quiet frames).
  double max_noise_gain_db = 1.0;
  double frame_s = 0.02;           // the track is cut into frames this long …
  double quiet_percentile = 30.0;  // … and those at or below this percentile of energy above
                                   // max_hz (no impact in them) are its quiet part
  int order = 4;                   // the detector's filter order
};

// The cutoff in Hz: max_hz, or the lowest half-octave step down to min_hz
// whose noise gain stays within max_noise_gain_db. Tracks too short for
// three frames keep max_hz. Throws fbd::Error (input) for a bad rate or
// options (min_hz <= 0, max_hz < min_hz or at or above Nyquist).
double highpass_from_quiet_part(const std::vector<float>& samples, int sample_rate_hz,
                                const QuietBandOptions& options = {});

}  // namespace fbd::audio
