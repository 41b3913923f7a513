#pragma once
// The bang of a flash event heard seconds later: hundreds of metres to
// kilometres away the air has taken its high frequencies and what arrives
// is a low rumble among wind and voices. The impact onset detector
// (onset_detector.h) looks for short, sharp, high-passed transients and
// would miss it. This stage looks in the rumble's band for a rise far above
// the local background (a running median over seconds, so slow wind gusts
// move it along) that comes fast and stays up, rejects harmonic rises
// (voices), and refines the strongest one's arrival by a variance change
// point (Akaike's criterion) on the band signal.
#include <optional>
#include <string>
#include <vector>

#include "fbd/io/media.h"

namespace fbd::audio {

struct BangSearchOptions {
  double band_low_hz = 20, band_high_hz = 400;  // where a distant rumble carries
  // The arrival is picked above most of the wind, whose buffeting of the
  // microphone lies mostly below 100 Hz and would blur the change point.
  double pick_low_hz = 80;
  double frame_s = 0.005;     // envelope step
  double hold_s = 0.15;       // the rise must last this long: the envelope's window
  double background_s = 3.0;  // the running median's span, just before each frame
  double min_snr_db = 10;     // above the background
  double leave_db = 3;        // where a rise leaves the background
  double max_rise_s = 0.3;    // from leaving the background to min_snr_db: slower is wind
  // A rise is a voice, not a bang, when above the band (to 3 kHz) it is harmonic (its
  // normalised autocorrelation at a pitch lag of 2.5–12.5 ms exceeds
  // max_periodicity in some 50 ms of it) and it adds there more than
  // min_voice_share of the power it adds in the rumble's band.
  double max_periodicity = 0.5;
  double min_voice_share = 0.2;
};

struct Bang {
  double t_bang_s = 0;       // the first arrival (the change point)
  double uncertainty_s = 0;  // half the change point's support interval (Δ criterion ≤ 1)
  double snr_db = 0;         // the envelope's peak above the background
  double periodicity = 0;
};

struct BangResult {
  std::optional<Bang> bang;      // the strongest candidate
  std::vector<Bang> candidates;  // every rise that passed, in time order
  int voice_like = 0, slow = 0;  // rises rejected, by reason
  std::string reason;            // set when there is no bang
};

// Searches arrivals in [t0_s, t1_s] (clipped to the track); the background
// uses the audio just before each rise, before t0_s too. Throws fbd::Error
// (input) for bad options or an empty span.
BangResult search_bang(const io::AudioTrack& track, double t0_s, double t1_s,
                       const BangSearchOptions& options = {});

}  // namespace fbd::audio
