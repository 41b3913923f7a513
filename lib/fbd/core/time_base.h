#pragma once
// Time on a clip's timeline. Times are seconds (double) or exact rationals
// taken from the container; conversions between frame index, timestamp and
// audio sample index are computed from integers, never by accumulating a
// period, so nothing drifts over a long clip.
#include <cstdint>
#include <string>
#include <vector>

namespace fbd {

struct Rational {
  int64_t num = 0;
  int64_t den = 1;

  double to_double() const { return static_cast<double>(num) / static_cast<double>(den); }
  Rational inverse() const;
  Rational reduced() const;
  bool valid() const { return den != 0; }
  std::string to_string() const;  // "240/1", "30000/1001"
};

bool operator==(const Rational& a, const Rational& b);

// Parses "240", "30000/1001" or "29.97" (decimal is approximated over 1000).
Rational parse_rational(const std::string& text);

// Seconds of a presentation timestamp in `time_base` units: pts·num/den.
double pts_to_seconds(int64_t pts, Rational time_base);
// Nearest pts for `t_s` in `time_base` units.
int64_t seconds_to_pts(double t_s, Rational time_base);

// Timestamp of frame n of a constant-rate stream starting at t0_s.
double frame_time_s(int64_t frame_index, Rational frame_rate, double t0_s = 0.0);
// Sample index (nearest) of time t_s for audio starting at t0_s.
int64_t sample_index(double t_s, int sample_rate_hz, double t0_s = 0.0);
// Time of sample n for audio starting at t0_s.
double sample_time_s(int64_t sample, int sample_rate_hz, double t0_s = 0.0);

// A video stream's real frame times (variable frame rate kept as is).
class FrameTimeline {
 public:
  FrameTimeline() = default;
  explicit FrameTimeline(std::vector<double> t_s);

  size_t size() const { return t_s_.size(); }
  bool empty() const { return t_s_.empty(); }
  double time_s(size_t frame_index) const { return t_s_.at(frame_index); }
  const std::vector<double>& times_s() const { return t_s_; }
  // Index of the frame whose timestamp is nearest to t_s.
  size_t nearest_frame(double t_s) const;
  // Index of the last frame at or before t_s, or -1 when t_s precedes all frames.
  int64_t frame_at_or_before(double t_s) const;
  // Median frame period; the nominal rate of a VFR stream.
  double median_period_s() const;

 private:
  std::vector<double> t_s_;
};

}  // namespace fbd
