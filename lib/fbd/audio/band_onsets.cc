#include "fbd/audio/band_onsets.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "fbd/audio/highpass.h"
#include "fbd/audio/level_track.h"
#include "fbd/audio/lowpass.h"
#include "fbd/core/error.h"
#include "fbd/core/time_base.h"

namespace fbd::audio {
namespace {

void require_band(bool ok, const char* field, const std::string& reason) {
  if (!ok) throw_input_error("band onset options", reason, field);
}

// The highest frequency a band filter may reach below Nyquist.
double usable_top_hz(int rate_hz) {
  return 0.45 * rate_hz;
}

// The candidates of one band: runs of frames whose level rises over the
// band's background by the threshold, each placed from its crossing.
void band_candidates(const std::vector<float>& samples, int fs, double t_start_s, double low_hz,
                     double high_hz, const BandOnsetOptions& o, std::vector<BandOnset>& out) {
  const int64_t n = static_cast<int64_t>(samples.size());
  const int64_t hop = ms_to_samples(o.hop_ms, fs);
  const int64_t window = std::max<int64_t>(ms_to_samples(o.min_window_ms, fs),
                                           std::llround(o.window_cycles * fs / low_hz));
  if (n < 2 * window) return;
  std::vector<float> y = highpass_butterworth(samples, fs, low_hz, o.filter_order);
  if (high_hz < usable_top_hz(fs)) y = lowpass_butterworth(y, fs, high_hz, o.filter_order);
  const PowerIndex power(y);
  const int64_t fine = std::max<int64_t>(ms_to_samples(o.min_window_ms, fs), window / 4);

  // Frame k is the window that ends at sample (k + 1)·hop; the first full one
  // ends at `window`.
  const int64_t frames = n / hop;
  const int64_t first_full = (window + hop - 1) / hop - 1;
  std::vector<double> level_db(frames);
  for (int64_t k = 0; k < frames; ++k) {
    const int64_t end = (k + 1) * hop;
    level_db[k] = power_db(power.mean(std::max<int64_t>(0, end - window), end));
  }
  const int64_t floor_span = std::max<int64_t>(1, std::llround(o.floor_window_s * 1e3 / o.hop_ms));
  const LevelBackground background = level_background(level_db, floor_span, o.floor_percentile);
  const int64_t apart = (window + hop - 1) / hop;  // frames back to a window sharing no sample
  const int64_t rise = std::max<int64_t>(1, std::llround(o.rise_window_ms / o.hop_ms));
  std::vector<double> reference_db(frames), recent;
  for (int64_t k = 0; k < frames; ++k) {
    reference_db[k] = background.floor_db[k];
    const int64_t hi = k - apart + 1, lo = std::max(first_full, hi - rise);
    if (hi > lo) {
      recent.assign(level_db.begin() + lo, level_db.begin() + hi);
      reference_db[k] = std::max(reference_db[k], percentile_of(recent, 50.0));
    }
  }
  auto rising = [&](int64_t k) {
    const double threshold = std::max(o.threshold_db, o.spread_factor * background.spread_db[k]);
    return level_db[k] - reference_db[k] >= threshold &&
           level_db[k] - background.floor_db[k] >= o.min_level_db && level_db[k] >= o.min_peak_dbfs;
  };
  for (int64_t k = first_full + apart; k < frames;) {
    if (!rising(k)) {
      ++k;
      continue;
    }
    const int64_t crossing = k;
    while (k < frames && rising(k)) ++k;
    // The window's mean keeps rising until the sound fills it.
    const int64_t last = std::min(frames, std::max(k, crossing + apart));
    int64_t peak = crossing;
    for (int64_t j = crossing; j < last; ++j)
      if (level_db[j] > level_db[peak]) peak = j;
    // Placed on a window a quarter as long: the first one, walking back from
    // its peak, that stands above base + max(6 dB, a quarter of the rise),
    // less the share of it the sound had filled (the coarse window's share
    // is too long a lever: a decaying thump's mean peaks low, and a slow
    // rise crosses late).
    const double base_db = reference_db[crossing];
    const int64_t crossing_end = (crossing + 1) * hop;
    const int64_t from = std::max<int64_t>(fine, crossing_end - window);
    const int64_t to = std::min<int64_t>(n, (peak + 1) * hop);
    int64_t fine_peak = from;
    for (int64_t e = from; e <= to; e += hop)
      if (power.mean(e - fine, e) > power.mean(fine_peak - fine, fine_peak)) fine_peak = e;
    const double peak_db = power_db(power.mean(fine_peak - fine, fine_peak));
    const double onset_db = base_db + std::max(6.0, 0.25 * (peak_db - base_db));
    int64_t first = fine_peak;
    for (int64_t e = fine_peak, below = 0; e >= from && below * hop < fine / 2; e -= hop) {
      if (power_db(power.mean(e - fine, e)) >= onset_db) {
        first = e;
        below = 0;
      } else {
        ++below;
      }
    }
    const double rise_at_first =
        std::pow(10.0, (power_db(power.mean(first - fine, first)) - base_db) / 10.0) - 1.0;
    const double rise_at_peak = std::pow(10.0, (peak_db - base_db) / 10.0) - 1.0;
    const double filled = std::clamp(rise_at_first / std::max(rise_at_peak, 1e-12), 0.0, 1.0);
    BandOnset c;
    c.onset_sample = std::max<int64_t>(0, first - std::llround(filled * static_cast<double>(fine)));
    c.t_onset_s = sample_time_s(c.onset_sample, fs, t_start_s);
    c.t_peak_s = sample_time_s((peak + 1) * hop, fs, t_start_s);
    c.band_low_hz = low_hz;
    c.band_high_hz = high_hz;
    c.rise_db = level_db[peak] - base_db;
    c.strength_db = level_db[peak] - background.floor_db[crossing];
    c.floor_dbfs = background.floor_db[crossing];
    out.push_back(c);
    k = std::max(k, last);
  }
}

}  // namespace

void validate(const BandOnsetOptions& o, int sample_rate_hz) {
  require_sample_rate(sample_rate_hz);
  require_band(o.band_edges_hz.size() >= 2, "band_edges_hz", "needs at least two edges");
  for (size_t i = 0; i < o.band_edges_hz.size(); ++i)
    require_band(o.band_edges_hz[i] > 0 && (i == 0 || o.band_edges_hz[i] > o.band_edges_hz[i - 1]),
                 "band_edges_hz", "must be positive and increasing");
  require_band(o.filter_order >= 2 && o.filter_order <= 8 && o.filter_order % 2 == 0,
               "filter_order", "must be even, 2 to 8");
  require_band(o.window_cycles > 0, "window_cycles", "must be positive");
  require_band(o.min_window_ms > 0, "min_window_ms", "must be positive");
  require_band(o.hop_ms > 0, "hop_ms", "must be positive");
  require_band(o.floor_window_s > 0, "floor_window_s", "must be positive");
  require_band(o.floor_percentile > 0 && o.floor_percentile <= 50, "floor_percentile",
               "must be in (0, 50]");
  require_band(o.rise_window_ms >= o.hop_ms, "rise_window_ms", "must be at least hop_ms");
  require_band(o.threshold_db > 0, "threshold_db", "must be positive");
  require_band(o.spread_factor >= 0, "spread_factor", "must not be negative");
  require_band(o.min_level_db >= 0, "min_level_db", "must not be negative");
  require_band(o.min_separation_s >= 0, "min_separation_s", "must not be negative");
  require_band(std::isfinite(o.min_peak_dbfs), "min_peak_dbfs", "must be finite");
}

std::vector<BandOnset> detect_band_onsets(const std::vector<float>& samples, int sample_rate_hz,
                                          double t_start_s, const BandOnsetOptions& o) {
  validate(o, sample_rate_hz);
  std::vector<BandOnset> candidates;
  for (size_t b = 0; b + 1 < o.band_edges_hz.size(); ++b) {
    const double low = o.band_edges_hz[b];
    if (low >= usable_top_hz(sample_rate_hz) / 1.5) break;
    const double high = std::min(o.band_edges_hz[b + 1], usable_top_hz(sample_rate_hz));
    band_candidates(samples, sample_rate_hz, t_start_s, low, high, o, candidates);
  }
  // Of candidates closer than the separation, the one that rose most stays.
  std::stable_sort(candidates.begin(), candidates.end(),
                   [](const BandOnset& a, const BandOnset& b) { return a.rise_db > b.rise_db; });
  std::vector<BandOnset> kept;
  for (const BandOnset& c : candidates)
    if (std::none_of(kept.begin(), kept.end(), [&](const BandOnset& k) {
          return std::fabs(k.t_onset_s - c.t_onset_s) < o.min_separation_s;
        }))
      kept.push_back(c);
  std::sort(kept.begin(), kept.end(),
            [](const BandOnset& a, const BandOnset& b) { return a.t_onset_s < b.t_onset_s; });
  return kept;
}

}  // namespace fbd::audio
