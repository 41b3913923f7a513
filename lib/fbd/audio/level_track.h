#pragma once
// The short-time level of a track and the background it stands on, shared by
// the whole-band onset detector and the band one (audio module internal).
#include <cstdint>
#include <vector>

namespace fbd::audio {

// Mean power of y over [lo, hi) from a prefix sum of squares.
class PowerIndex {
 public:
  explicit PowerIndex(const std::vector<float>& y);
  int64_t size() const { return static_cast<int64_t>(prefix_.size()) - 1; }
  double mean(int64_t lo, int64_t hi) const;  // clamped to the track; 0 when empty

 private:
  std::vector<double> prefix_;  // prefix_[i] = sum of y[0..i)^2
};

// Throws fbd::Error (input) unless the rate is positive.
void require_sample_rate(int rate_hz);

// `ms` milliseconds in samples at `rate_hz`, at least one.
int64_t ms_to_samples(double ms, int rate_hz);

constexpr double kTinyPower = 1e-14;  // -140 dB: keeps digital silence finite
double power_db(double power);

// Value at percentile p (0..100) of v, reordering v. v must not be empty.
double percentile_of(std::vector<double>& v, double p);

// The background of each frame over a trailing window of `span` frames: the
// floor is the `floor_pct` percentile of the level, so sounds filling up to
// 1 − floor_pct of the window leave it alone; the spread is the robust
// standard deviation (1.4826 · MAD) of the level about its running 11-frame
// median, i.e. its fast fluctuation, which slow trends such as a decaying
// reverberation tail do not inflate. Evaluated every span/50 frames and
// held. Near the start, where less than a window of history exists, the
// window reaches forward.
struct LevelBackground {
  std::vector<double> floor_db;
  std::vector<double> spread_db;
};
LevelBackground level_background(const std::vector<double>& level_db, int64_t span,
                                 double floor_pct);

}  // namespace fbd::audio
