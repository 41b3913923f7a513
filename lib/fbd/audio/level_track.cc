#include "fbd/audio/level_track.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "fbd/core/error.h"

namespace fbd::audio {

PowerIndex::PowerIndex(const std::vector<float>& y) : prefix_(y.size() + 1, 0.0) {
  for (size_t i = 0; i < y.size(); ++i)
    prefix_[i + 1] = prefix_[i] + static_cast<double>(y[i]) * y[i];
}

double PowerIndex::mean(int64_t lo, int64_t hi) const {
  lo = std::clamp<int64_t>(lo, 0, size());
  hi = std::clamp<int64_t>(hi, 0, size());
  return hi > lo ? (prefix_[hi] - prefix_[lo]) / static_cast<double>(hi - lo) : 0.0;
}

void require_sample_rate(int rate_hz) {
  if (rate_hz <= 0)
    throw_input_error("audio track", "sample rate must be positive, got " + std::to_string(rate_hz),
                      "sample_rate_hz");
}

int64_t ms_to_samples(double ms, int rate_hz) {
  return std::max<int64_t>(1, std::llround(ms * 1e-3 * rate_hz));
}

double power_db(double power) {
  return 10.0 * std::log10(power + kTinyPower);
}

double percentile_of(std::vector<double>& v, double p) {
  const size_t i = std::min(v.size() - 1, static_cast<size_t>(p / 100.0 * (v.size() - 1) + 0.5));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(i), v.end());
  return v[i];
}

LevelBackground level_background(const std::vector<double>& level_db, int64_t span,
                                 double floor_pct) {
  const int64_t n = static_cast<int64_t>(level_db.size());
  const int64_t stride = std::max<int64_t>(1, span / 50);
  constexpr int64_t kHalf = 5;
  std::vector<double> fluctuation(level_db.size());
  std::vector<double> scratch;
  for (int64_t k = 0; k < n; ++k) {
    scratch.assign(level_db.begin() + std::max<int64_t>(0, k - kHalf),
                   level_db.begin() + std::min(n, k + kHalf + 1));
    fluctuation[k] = std::fabs(level_db[k] - percentile_of(scratch, 50.0));
  }
  LevelBackground b{std::vector<double>(level_db.size()), std::vector<double>(level_db.size())};
  for (int64_t s = 0; s < n; s += stride) {
    const int64_t lo = std::max<int64_t>(0, s - span);
    const int64_t hi = std::min<int64_t>(n - 1, std::max(s, lo + span));
    scratch.assign(level_db.begin() + lo, level_db.begin() + hi + 1);
    const double floor_db = percentile_of(scratch, floor_pct);
    scratch.assign(fluctuation.begin() + lo, fluctuation.begin() + hi + 1);
    const double spread_db = 1.4826 * percentile_of(scratch, 50.0);
    const int64_t end = std::min(n, s + stride);
    std::fill(b.floor_db.begin() + s, b.floor_db.begin() + end, floor_db);
    std::fill(b.spread_db.begin() + s, b.spread_db.begin() + end, spread_db);
  }
  return b;
}

}  // namespace fbd::audio
