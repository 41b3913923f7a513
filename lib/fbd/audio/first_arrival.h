#pragma once
// The first arrival of an impact's sound to the sample, from the onset
// detector's coarse onset. The detector's onset is where the envelope has
// climbed some decibels above the floor, a millisecond or more after the
// sound began; a delay of 1 ms is 0.34 m. The picker splits the high-passed
// waveform around the coarse onset into a noise part and a signal part at the
// sample where the two are best told apart (Akaike's information criterion:
// each part modelled as zero-mean noise of its own variance), which needs
// no threshold and does not depend on how loud the impact is.
#include <cstdint>
#include <string>

#include "fbd/audio/onset_detector.h"
#include "fbd/io/media.h"

namespace fbd::audio {

struct FirstArrivalOptions {
  double highpass_hz = 200;  // the detector's band (0: none): wind and hum mask the start
  // The band's top for an onset found in one octave band alone (0: none): a
  // louder sound outside the band would decide the split.
  double lowpass_hz = 0;
  double noise_s = 0.03;  // noise taken before the coarse onset
  // The signal part runs signal_s past the first sample where the sound
  // stands clear_db above the noise part (a coarse onset can fall in the
  // noise before it), and never past the envelope's peak + after_peak_s: a
  // loud tail would outweigh a soft start, and the split would move to where
  // the sound grows loud.
  double signal_s = 0.001;
  double clear_db = 10;
  double after_peak_s = 0.0005;
  double settle_s = 0.02;  // the filter's run-in before the noise part
  // The split's uncertainty: half the span of samples whose criterion lies
  // within this of its minimum (a log-likelihood ratio of about 1 per unit).
  double within = 2.0;
};

struct FirstArrival {
  bool refined = false;    // false: the coarse onset is returned, with the reason
  double t_arrival_s = 0;  // clip timeline
  int64_t arrival_sample = 0;
  double uncertainty_s = 0;  // of the split (0.5 ms when not refined)
  std::string reason;
};

// `earliest_s`: nothing before this belongs to the noise part (the previous
// impact's sound, say). Throws fbd::Error (input) on bad options.
FirstArrival pick_first_arrival(const io::AudioTrack& track, const ImpactOnset& coarse,
                                double earliest_s, const FirstArrivalOptions& options = {});

}  // namespace fbd::audio
