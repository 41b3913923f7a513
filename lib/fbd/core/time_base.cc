#include "fbd/core/time_base.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "fbd/core/error.h"

namespace fbd {

Rational Rational::inverse() const { return Rational{den, num}; }

Rational Rational::reduced() const {
  if (den == 0) return *this;
  int64_t g = std::gcd(num, den);
  if (g == 0) g = 1;
  Rational r{num / g, den / g};
  if (r.den < 0) r = Rational{-r.num, -r.den};
  return r;
}

std::string Rational::to_string() const { return std::to_string(num) + "/" + std::to_string(den); }

bool operator==(const Rational& a, const Rational& b) {
  return a.num * b.den == b.num * a.den && a.den != 0 && b.den != 0;
}

Rational parse_rational(const std::string& text) {
  auto bad = [&] { throw_input_error(text, "not a rate (expected e.g. 240, 30000/1001 or 29.97)"); };
  try {
    const auto slash = text.find('/');
    if (slash != std::string::npos) {
      size_t used = 0;
      Rational r{std::stoll(text.substr(0, slash), &used), 1};
      if (used != slash) bad();
      const std::string den = text.substr(slash + 1);
      r.den = std::stoll(den, &used);
      if (used != den.size() || r.den == 0) bad();
      return r.reduced();
    }
    size_t used = 0;
    const double v = std::stod(text, &used);
    if (used != text.size() || !std::isfinite(v)) bad();
    if (v == std::floor(v)) return Rational{static_cast<int64_t>(v), 1};
    return Rational{static_cast<int64_t>(std::llround(v * 1000.0)), 1000}.reduced();
  } catch (const std::logic_error&) {
    bad();
  }
  return {};
}

double pts_to_seconds(int64_t pts, Rational tb) {
  // Split into whole and fractional parts of the denominator to keep precision
  // for large pts values.
  const int64_t whole = pts / tb.den;
  const int64_t rest = pts % tb.den;
  return static_cast<double>(whole) * static_cast<double>(tb.num) +
         static_cast<double>(rest) * static_cast<double>(tb.num) / static_cast<double>(tb.den);
}

int64_t seconds_to_pts(double t_s, Rational tb) {
  return static_cast<int64_t>(std::llround(t_s * static_cast<double>(tb.den) /
                                           static_cast<double>(tb.num)));
}

double frame_time_s(int64_t frame_index, Rational frame_rate, double t0_s) {
  // n frames at num/den fps last n·den/num seconds.
  return t0_s + pts_to_seconds(frame_index, frame_rate.inverse());
}

int64_t sample_index(double t_s, int sample_rate_hz, double t0_s) {
  return static_cast<int64_t>(std::llround((t_s - t0_s) * sample_rate_hz));
}

double sample_time_s(int64_t sample, int sample_rate_hz, double t0_s) {
  return t0_s + pts_to_seconds(sample, Rational{1, sample_rate_hz});
}

FrameTimeline::FrameTimeline(std::vector<double> t_s) : t_s_(std::move(t_s)) {
  if (!std::is_sorted(t_s_.begin(), t_s_.end()))
    throw_internal_error("FrameTimeline", "frame times are not in presentation order");
}

size_t FrameTimeline::nearest_frame(double t_s) const {
  if (t_s_.empty()) throw_internal_error("FrameTimeline", "no frames");
  auto it = std::lower_bound(t_s_.begin(), t_s_.end(), t_s);
  if (it == t_s_.end()) return t_s_.size() - 1;
  if (it == t_s_.begin()) return 0;
  auto prev = std::prev(it);
  return static_cast<size_t>((t_s - *prev <= *it - t_s ? prev : it) - t_s_.begin());
}

int64_t FrameTimeline::frame_at_or_before(double t_s) const {
  auto it = std::upper_bound(t_s_.begin(), t_s_.end(), t_s);
  return static_cast<int64_t>(it - t_s_.begin()) - 1;
}

double FrameTimeline::median_period_s() const {
  if (t_s_.size() < 2) return 0.0;
  std::vector<double> d(t_s_.size() - 1);
  for (size_t i = 1; i < t_s_.size(); ++i) d[i - 1] = t_s_[i] - t_s_[i - 1];
  std::nth_element(d.begin(), d.begin() + d.size() / 2, d.end());
  return d[d.size() / 2];
}

}  // namespace fbd
