#pragma once
// Candidate impact onsets in a recorded track. An impact is a sound whose
// short-time energy climbs far above the background within a few
// milliseconds; speech, wind gusts and music mostly climb more slowly or less
// far. The detector returns every such candidate with its strength and a
// confidence, and leaves deciding which one belongs to the video to the caller.
// The acoustic onset is not the collision instant (a soft contact is heard a
// little after it touches); the onset here is a coarse, millisecond-level
// window anchor. Method and defaults: docs/audio-events.md.
#include <cstdint>
#include <string>
#include <vector>

#include "fbd/audio/band_onsets.h"
#include "fbd/io/media.h"

namespace fbd::audio {

enum class HighpassChoice {
  kFixed,          // highpass_hz as given
  kFromQuietPart,  // highpass_hz or lower, as far as the recording's quiet part allows
};

std::string to_string(HighpassChoice choice);
// "fixed" or "quiet-part"; throws fbd::Error (input) listing them.
HighpassChoice parse_highpass_choice(const std::string& name);

struct OnsetOptions {
  // Removes wind, handling noise, traffic rumble and mains hum, where phone
  // recordings carry most of their noise; a tone below ~200 Hz also makes the
  // 2 ms energy swing with its own waveform. Soft impacts and heel strikes (a
  // dull thump under 200 Hz) need a lower cutoff, which costs nothing where
  // the background is quiet down there: kFromQuietPart measures that on the
  // recording itself (audio/quiet_band.h).
  HighpassChoice highpass = HighpassChoice::kFromQuietPart;
  double highpass_hz = 200.0;      // the cutoff, or the highest one chosen; 0: no filter
  double min_highpass_hz = 35.0;   // the lowest one chosen
  double max_noise_gain_db = 1.0;  // a lower cutoff may raise the quiet part's noise this much
  int highpass_order = 4;
  // Short-time energy: 2 ms windows every 1 ms resolve two impacts a few ms
  // apart and still average enough samples (96 at 48 kHz) to be steady in noise.
  double window_ms = 2.0;
  double hop_ms = 1.0;
  // Noise floor: the 20th percentile of the energy over the preceding half
  // second. Like a median it ignores impacts, but keeps doing so while
  // impacts, their reverberation and other sounds fill up to 80% of the span
  // (short, busy clips).
  double floor_window_s = 0.5;
  double floor_percentile = 20.0;
  // Novelty: energy now over the larger of the noise floor and the median
  // energy of the `rise_window_ms` before. Impacts climb within about a
  // contact time (< 16 ms); a slower swell carries that median along.
  double rise_window_ms = 10.0;
  // A rise of 10 dB (ten times the power) over the background makes a candidate.
  double threshold_db = 10.0;
  // ... and so does a climb out of the background (within climb_quiet_db of
  // the floor) to climb_db above the floor within climb_window_ms, however
  // slowly or in however many steps it climbs: longer than a soft body's
  // contact (< 16 ms) and the few ms between two bodies landing together.
  // 0 turns it off.
  double climb_db = 15.0;
  double climb_window_ms = 25.0;
  double climb_quiet_db = 3.0;
  // ... and at least this many robust standard deviations (1.4826 · MAD) of
  // the fast fluctuation of the level (about its 11 ms running median), so
  // fluctuating noise (wind, babble) must be exceeded by more than steady hiss. Steady white noise
  // has a spread of about 0.6 dB in 2 ms windows, so it never raises the 10 dB.
  double spread_factor = 3.0;
  // Candidates closer than this keep only the stronger one: shorter than the
  // 30 ms between two distinct bounces, longer than one impact's rise.
  double min_separation_s = 0.02;
  // Impacts the whole band cannot see inside a louder sound but one octave
  // band can (band_onsets.h): a band candidate with no whole-band onset
  // within min_separation_s is added (docs/audio-events.md).
  bool band_onsets = true;
  BandOnsetOptions bands;
  // Refinement: the onset is the first sample, walking back from the peak,
  // where the 0.5 ms envelope is above floor + max(onset_margin_db,
  // onset_fraction · (peak − floor)) in dB.
  double envelope_ms = 0.5;
  double onset_fraction = 0.25;
  double onset_margin_db = 6.0;
  // Dips of the envelope below the threshold shorter than this do not end the
  // walk back: a low tone's squared envelope dips twice a period (every 5 ms at
  // 100 Hz), each dip below a threshold ~9 dB under the peak lasting ~1 ms.
  double onset_gap_ms = 2.5;
  // Peaks quieter than this (dB re full scale, mean power) are quantisation noise.
  double min_peak_dbfs = -80.0;
  // Samples at or above this magnitude count as clipped.
  double clip_level = 0.99;
  // Confidence halves when the onset-to-peak time reaches this.
  double sharp_rise_ms = 5.0;
};

struct ImpactOnset {
  double t_onset_s = 0;      // clip timeline
  double t_peak_s = 0;       // peak of the 0.5 ms envelope
  int64_t onset_sample = 0;  // index into the track
  double strength_db = 0;    // peak short-time energy above the noise floor
  double floor_dbfs = 0;     // noise floor at the onset, mean power dB re full scale
  double confidence = 0;     // 0..1: strength and sharpness of the rise
  bool clipped = false;      // samples near full scale between onset and peak + 5 ms
  double highpass_hz = 0;    // the high-pass it was found behind (0: none)
  double band_high_hz = 0;   // found in the band up to here alone (0: all above highpass_hz)
};

// Candidates sorted by onset time. Throws fbd::Error (input) on a bad sample
// rate or option. A track shorter than one window has no candidates.
std::vector<ImpactOnset> detect_impact_onsets(const io::AudioTrack& track,
                                              const OnsetOptions& options = {});
std::vector<ImpactOnset> detect_impact_onsets(const std::vector<float>& samples, int sample_rate_hz,
                                              double t_start_s, const OnsetOptions& options = {});

// The same with the cutoff already chosen (chosen_highpass_hz): filtered at
// cutoff_hz, and where that is below options.highpass_hz the impacts found
// at highpass_hz too keep that onset (docs/audio-events.md).
std::vector<ImpactOnset> detect_impact_onsets_below(const std::vector<float>& samples,
                                                    int sample_rate_hz, double t_start_s,
                                                    const OnsetOptions& options, double cutoff_hz);

// Throws fbd::Error (input) naming the first option that makes no sense.
void validate(const OnsetOptions& options, int sample_rate_hz);

// The cutoff the detector filters with: highpass_hz when fixed (or 0), else
// the one the quiet part allows.
double chosen_highpass_hz(const std::vector<float>& samples, int sample_rate_hz,
                          const OnsetOptions& options);

}  // namespace fbd::audio
