#pragma once
// Impact onsets found band by band. The whole-band detector
// (onset_detector.h) sees a sound only where it rises above everything else
// in the track; an impact that lands inside a louder sound's ringing, or a
// few ms from a louder impact, is lost there although it rises far above
// that sound in its own band (a foam ball's thump under 250 Hz inside a
// distractor that rings above 1 kHz). Each octave band gets the same test of
// a rise over its own background, with a window long enough for a steady
// level at that band's width. Method: docs/audio-events.md.
#include <cstdint>
#include <vector>

namespace fbd::audio {

struct BandOnsetOptions {
  // Octave bands (edges in Hz); the top band ends at the edge or below Nyquist.
  // Nothing below 62.5 Hz: wind and mains hum live there, and the window
  // four cycles of 31 Hz need (128 ms) would place an onset no better than
  // the whole band does behind its high-pass.
  std::vector<double> band_edges_hz = {62.5, 125, 250, 500, 1000, 2000, 4000, 8000, 16000};
  int filter_order = 4;  // of each edge's Butterworth high- and low-pass
  // A band's level is its mean power over the last window_cycles periods of
  // its lower edge, at least min_window_ms: four cycles leave about four
  // degrees of freedom in the narrowest bands, a spread of about 2 dB.
  double window_cycles = 4.0;
  double min_window_ms = 4.0;
  double hop_ms = 1.0;
  // Background per band as in the whole-band detector: the floor is the 20th
  // percentile over the trailing half second, the spread the robust
  // deviation of the level's fast fluctuation.
  double floor_window_s = 0.5;
  double floor_percentile = 20.0;
  // Novelty: the level over the larger of the floor and the median level of
  // the rise_window_ms before the window began (windows that share no sample
  // with this one).
  double rise_window_ms = 20.0;
  // A rise of this much over the band's background, and over spread_factor
  // times its fluctuation: more than the whole band's 10 dB, since a band is
  // a few hundred Hz of noise, not the whole track's.
  double threshold_db = 15.0;
  double spread_factor = 3.0;
  // ... and the band's level this far above its floor (a rise out of a band's
  // own quiet tail is no sound).
  double min_level_db = 15.0;
  // Candidates closer than this, in any bands, keep only the one that rose
  // most: one impact rises in several bands at once.
  double min_separation_s = 0.02;
  double min_peak_dbfs = -80.0;  // quieter peaks are quantisation noise
};

struct BandOnset {
  double t_onset_s = 0;  // clip timeline
  double t_peak_s = 0;   // end of the window where the band's level peaked
  int64_t onset_sample = 0;
  double band_low_hz = 0, band_high_hz = 0;  // the band it rose most in
  double rise_db = 0;                        // peak level over the band's background at the rise
  double strength_db = 0;                    // peak level over the band's floor
  double floor_dbfs = 0;                     // the band's floor, mean power dB re full scale
};

// Candidates sorted by onset time. The onset is placed from the crossing:
// for a step in power, a window's mean rises linearly as the sound fills it,
// so the share of the window the sound had filled at the crossing is
// (10^(rise at crossing/10) − 1) / (10^(peak rise/10) − 1). Throws
// fbd::Error (input) on a bad rate or option.
std::vector<BandOnset> detect_band_onsets(const std::vector<float>& samples, int sample_rate_hz,
                                          double t_start_s, const BandOnsetOptions& options = {});

// Throws fbd::Error (input) naming the first option that makes no sense.
void validate(const BandOnsetOptions& options, int sample_rate_hz);

}  // namespace fbd::audio
