#include "fbd/audio/bang_search.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "fbd/audio/highpass.h"
#include "fbd/audio/lowpass.h"
#include "fbd/core/error.h"
#include "fbd/core/strprintf.h"

namespace fbd::audio {
namespace {

std::vector<float> band(const std::vector<float>& x, int rate_hz, double lo_hz, double hi_hz) {
  return lowpass_butterworth(highpass_butterworth(x, rate_hz, lo_hz, 4), rate_hz, hi_hz, 4);
}

// Largest normalised autocorrelation over a voice's pitch lags in
// x[begin, end).
double autocorrelation_peak(const std::vector<float>& x, size_t begin, size_t end, int rate_hz) {
  const size_t lag0 = static_cast<size_t>(0.0025 * rate_hz),
               lag1 = static_cast<size_t>(0.0125 * rate_hz);
  if (end <= begin + lag1 + 1) return 0;
  double best = 0;
  for (size_t lag = lag0; lag <= lag1; ++lag) {
    double xy = 0, xx = 0, yy = 0;
    for (size_t i = begin; i + lag < end; ++i) {
      xy += static_cast<double>(x[i]) * x[i + lag];
      xx += static_cast<double>(x[i]) * x[i];
      yy += static_cast<double>(x[i + lag]) * x[i + lag];
    }
    if (xx > 0 && yy > 0) best = std::max(best, xy / std::sqrt(xx * yy));
  }
  return best;
}

// A voice holds its pitch for tens of milliseconds, not for a whole
// syllable: the best of 50 ms pieces of the rise.
double periodicity(const std::vector<float>& x, size_t begin, size_t end, int rate_hz) {
  const size_t piece = static_cast<size_t>(0.05 * rate_hz);
  double best = 0;
  for (size_t a = begin; a + piece <= end; a += piece)
    best = std::max(best, autocorrelation_peak(x, a, a + piece, rate_hz));
  return best;
}

// The variance change point in x[begin, end): the split k that minimises
// k·ln σ²(before) + (n−k−1)·ln σ²(after). Returns k and the half-width of
// the splits within 1 of the minimum once the criterion is counted in
// independent samples (`independent`: their share of all, 2·bandwidth / rate).
std::pair<size_t, double> change_point(const std::vector<float>& x, size_t begin, size_t end,
                                       size_t margin, double independent) {
  const size_t n = end - begin;
  std::vector<double> s1(n + 1, 0), s2(n + 1, 0);
  for (size_t i = 0; i < n; ++i) {
    s1[i + 1] = s1[i] + x[begin + i];
    s2[i + 1] = s2[i] + static_cast<double>(x[begin + i]) * x[begin + i];
  }
  auto var = [&](size_t a, size_t b) {  // of x[begin+a, begin+b)
    const double m = (s1[b] - s1[a]) / (b - a);
    return std::max((s2[b] - s2[a]) / (b - a) - m * m, 1e-30);
  };
  std::vector<double> aic(n, INFINITY);
  size_t best = margin;
  for (size_t k = margin; k + margin < n; ++k) {
    aic[k] = k * std::log(var(0, k)) + (n - k - 1) * std::log(var(k, n));
    if (aic[k] < aic[best]) best = k;
  }
  size_t lo = best, hi = best;
  for (size_t k = margin; k + margin < n; ++k)
    if (independent * (aic[k] - aic[best]) <= 1) lo = std::min(lo, k), hi = std::max(hi, k);
  return {begin + best, 0.5 * static_cast<double>(hi - lo)};
}

// Power in x[begin, end) above the background: the median power of 50 ms
// pieces over the `background` samples before `guard` samples ahead of begin.
double added_power(const std::vector<float>& x, size_t begin, size_t end, size_t background,
                   size_t guard, int rate_hz) {
  auto power = [&](size_t a, size_t b) {
    double p = 0;
    for (size_t i = a; i < b; ++i) p += static_cast<double>(x[i]) * x[i];
    return b > a ? p / (b - a) : 0.0;
  };
  const size_t piece = static_cast<size_t>(0.05 * rate_hz);
  const size_t bg_end = begin >= guard ? begin - guard : 0;
  const size_t bg_begin = bg_end >= background ? bg_end - background : 0;
  std::vector<double> pieces;
  for (size_t a = bg_begin; a + piece <= bg_end; a += piece) pieces.push_back(power(a, a + piece));
  double bg = 0;
  if (!pieces.empty()) {
    std::nth_element(pieces.begin(), pieces.begin() + pieces.size() / 2, pieces.end());
    bg = pieces[pieces.size() / 2];
  }
  return std::max(0.0, power(begin, end) - bg);
}

}  // namespace

BangResult search_bang(const io::AudioTrack& track, double t0_s, double t1_s,
                       const BangSearchOptions& o) {
  const int rate = track.sample_rate_hz;
  if (rate <= 0) throw_input_error("bang search", "the audio track has no sample rate");
  if (!(o.frame_s > 0) || !(o.hold_s >= o.frame_s) || !(o.background_s > o.hold_s) ||
      !(o.band_high_hz > o.band_low_hz))
    throw_input_error("bang search", "frame, hold and background spans and the band must increase");
  const double track_end_s = track.t_start_s + track.duration_s();
  t0_s = std::max(t0_s, track.t_start_s);
  t1_s = std::min(t1_s, track_end_s - o.hold_s);
  BangResult result;
  if (!(t1_s > t0_s)) {
    result.reason = "the search span lies outside the audio track";
    return result;
  }
  // The section searched: the background before t0, the hold after t1,
  // and a little more for the filters to settle.
  const double guard_s = o.hold_s + 0.05;
  const int64_t first =
      std::max<int64_t>(0, track.sample_at(t0_s - o.background_s - guard_s - 0.5));
  const int64_t last = std::min<int64_t>(static_cast<int64_t>(track.samples.size()),
                                         track.sample_at(t1_s + o.hold_s + 1.0));
  const std::vector<float> section(track.samples.begin() + first, track.samples.begin() + last);
  const std::vector<float> low = band(section, rate, o.band_low_hz, o.band_high_hz);
  const std::vector<float> voice =
      band(section, rate, o.band_high_hz, std::min(3000.0, 0.45 * rate));
  const std::vector<float> pick = band(section, rate, o.pick_low_hz, o.band_high_hz);

  // Envelope: the band's power over the hold, in dB, every frame_s.
  const size_t hop = std::max<size_t>(1, static_cast<size_t>(std::lround(o.frame_s * rate)));
  const size_t hold = static_cast<size_t>(std::lround(o.hold_s * rate));
  std::vector<double> cum(low.size() + 1, 0);
  for (size_t i = 0; i < low.size(); ++i)
    cum[i + 1] = cum[i] + static_cast<double>(low[i]) * low[i];
  std::vector<double> env_db;
  for (size_t s = 0; s + hold <= low.size(); s += hop)
    env_db.push_back(10 * std::log10((cum[s + hold] - cum[s]) / hold + 1e-20));
  const double t_section_s = track.time_of_sample_s(first);
  auto t_frame = [&](size_t f) { return t_section_s + static_cast<double>(f * hop) / rate; };
  auto frame_at = [&](double t) {
    return static_cast<size_t>(std::max(0.0, std::ceil((t - t_section_s) * rate / hop)));
  };

  // Background: the median envelope over background_s ending guard_s before
  // the frame (so the rise's own window is not in it), every 10 frames.
  const size_t bg_frames = static_cast<size_t>(o.background_s / o.frame_s);
  const size_t guard_frames = static_cast<size_t>(std::ceil(guard_s / o.frame_s));
  std::vector<double> bg(env_db.size(), NAN);
  for (size_t f = 0; f < env_db.size(); f += 10) {
    const size_t end = f >= guard_frames ? f - guard_frames : 0;
    const size_t begin = end >= bg_frames ? end - bg_frames : 0;
    if (end < begin + bg_frames / 6) continue;  // under half a second before: unknown
    std::vector<double> w(env_db.begin() + begin, env_db.begin() + end);
    std::nth_element(w.begin(), w.begin() + w.size() / 2, w.end());
    for (size_t g = f; g < std::min(f + 10, env_db.size()); ++g) bg[g] = w[w.size() / 2];
  }

  const size_t f0 = frame_at(t0_s), f1 = std::min(env_db.size(), frame_at(t1_s) + 1);
  const size_t rise_frames = static_cast<size_t>(std::ceil(o.max_rise_s / o.frame_s));
  double largest_db = -INFINITY, largest_t_s = t0_s;
  for (size_t f = f0; f < f1; ++f) {
    if (std::isnan(bg[f])) continue;
    const double snr = env_db[f] - bg[f];
    if (snr > largest_db) largest_db = snr, largest_t_s = t_frame(f);
    if (snr < o.min_snr_db) continue;
    const double level = bg[f];
    // It must have left the background within max_rise_s: slower is a gust.
    bool fast = false;
    for (size_t j = f >= rise_frames ? f - rise_frames : 0; j < f && !fast; ++j)
      fast = env_db[j] - level <= o.leave_db;
    // The candidate lasts while it stays above half the threshold.
    size_t end = f;
    double peak = snr;
    while (end < env_db.size() && env_db[end] - level >= 0.5 * o.min_snr_db)
      peak = std::max(peak, env_db[end] - level), ++end;
    if (!fast) {
      ++result.slow;
      f = end;
      continue;
    }
    // A voice: harmonic, and carrying a good share of its power above the
    // rumble's band. A bang's own spill there is weak (far) or noise (near).
    const size_t s_begin = f * hop, s_end = std::min(voice.size(), s_begin + hold);
    const double per = periodicity(voice, s_begin, s_end, rate);
    const size_t bg_samples = static_cast<size_t>(o.background_s * rate);
    const size_t guard_samples = static_cast<size_t>(guard_s * rate);
    const double voice_share =
        added_power(voice, s_begin, s_end, bg_samples, guard_samples, rate) /
        std::max(added_power(low, s_begin, s_end, bg_samples, guard_samples, rate), 1e-30);
    if (per > o.max_periodicity && voice_share > o.min_voice_share) {
      ++result.voice_like;
      f = end;
      continue;
    }
    // The arrival lies in the crossing frame's window or just before it.
    const size_t margin = static_cast<size_t>(0.01 * rate);
    const size_t a =
        s_begin >= static_cast<size_t>(0.3 * rate) ? s_begin - static_cast<size_t>(0.3 * rate) : 0;
    const size_t b = std::min(pick.size(), s_begin + hold + static_cast<size_t>(0.05 * rate));
    if (b <= a + 3 * margin) {
      f = end;
      continue;
    }
    const auto [k, half_width] =
        change_point(pick, a, b, margin, 2 * (o.band_high_hz - o.pick_low_hz) / rate);
    Bang bang;
    bang.t_bang_s = track.time_of_sample_s(first + static_cast<int64_t>(k));
    bang.uncertainty_s = std::max(half_width, 1.0) / rate;
    bang.snr_db = peak;
    bang.periodicity = per;
    result.candidates.push_back(bang);
    f = end;
  }
  for (const Bang& b : result.candidates)
    if (!result.bang || b.snr_db > result.bang->snr_db) result.bang = b;
  if (!result.bang) {
    result.reason = strprintf("no rise in %.0f-%.0f Hz %.0f dB above its background", o.band_low_hz,
                              o.band_high_hz, o.min_snr_db) +
                    strprintf(" in %.2f-%.2f s", t0_s, t1_s) +
                    (std::isfinite(largest_db)
                         ? strprintf(" (largest %.1f dB at %.2f s)", largest_db, largest_t_s)
                         : std::string());
    if (result.voice_like)
      result.reason += "; " + std::to_string(result.voice_like) + " voice-like";
    if (result.slow) result.reason += "; " + std::to_string(result.slow) + " too slow (wind)";
  }
  return result;
}

}  // namespace fbd::audio
