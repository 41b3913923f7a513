#include "fbd/audio/onset_detector.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "fbd/audio/highpass.h"
#include "fbd/audio/level_track.h"
#include "fbd/audio/quiet_band.h"
#include "fbd/core/enum_names.h"
#include "fbd/core/error.h"
#include "fbd/core/time_base.h"

namespace fbd::audio {
namespace {

void require(bool ok, const char* field, const std::string& reason) {
  if (!ok) throw_input_error("onset options", reason, field);
}

double logistic(double x) {
  return 1.0 / (1.0 + std::exp(-x));
}

}  // namespace

void validate(const OnsetOptions& o, int sample_rate_hz) {
  require_sample_rate(sample_rate_hz);
  require(o.highpass_hz >= 0.0 && o.highpass_hz < 0.5 * sample_rate_hz, "highpass_hz",
          "must be 0 (off) or below the Nyquist frequency");
  require(o.window_ms > 0.0, "window_ms", "must be positive");
  require(o.hop_ms > 0.0 && o.hop_ms <= o.window_ms, "hop_ms", "must be in (0, window_ms]");
  require(o.floor_window_s > 0.0, "floor_window_s", "must be positive");
  require(o.floor_percentile > 0.0 && o.floor_percentile <= 50.0, "floor_percentile",
          "must be in (0, 50]");
  require(o.onset_gap_ms > 0.0, "onset_gap_ms", "must be positive");
  require(o.rise_window_ms >= o.hop_ms, "rise_window_ms", "must be at least hop_ms");
  require(o.threshold_db > 0.0, "threshold_db", "must be positive");
  require(o.climb_db == 0.0 || o.climb_db >= o.threshold_db, "climb_db",
          "must be 0 (off) or at least threshold_db");
  require(o.climb_window_ms >= o.hop_ms, "climb_window_ms", "must be at least hop_ms");
  require(o.climb_quiet_db >= 0.0, "climb_quiet_db", "must not be negative");
  require(o.min_highpass_hz > 0.0, "min_highpass_hz", "must be positive");
  require(o.max_noise_gain_db >= 0.0, "max_noise_gain_db", "must not be negative");
  require(o.spread_factor >= 0.0, "spread_factor", "must not be negative");
  require(o.min_separation_s >= 0.0, "min_separation_s", "must not be negative");
  require(o.envelope_ms > 0.0, "envelope_ms", "must be positive");
  require(o.onset_fraction >= 0.0 && o.onset_fraction < 1.0, "onset_fraction", "must be in [0, 1)");
  require(o.onset_margin_db >= 0.0, "onset_margin_db", "must not be negative");
  require(o.clip_level > 0.0, "clip_level", "must be positive");
  require(o.sharp_rise_ms > 0.0, "sharp_rise_ms", "must be positive");
  require(std::isfinite(o.min_peak_dbfs), "min_peak_dbfs", "must be finite");
}

namespace {
constexpr EnumNames<HighpassChoice, 2> kHighpassNames = {
    {{HighpassChoice::kFixed, "fixed"}, {HighpassChoice::kFromQuietPart, "quiet-part"}}};
}  // namespace

std::string to_string(HighpassChoice choice) {
  return enum_name(kHighpassNames, choice);
}

HighpassChoice parse_highpass_choice(const std::string& name) {
  return parse_enum(kHighpassNames, name, "onset high-pass choice", "onset_highpass");
}

double chosen_highpass_hz(const std::vector<float>& samples, int sample_rate_hz,
                          const OnsetOptions& o) {
  if (o.highpass == HighpassChoice::kFixed || o.highpass_hz <= 0.0) return o.highpass_hz;
  QuietBandOptions q;
  q.max_hz = o.highpass_hz;
  q.min_hz = std::min(o.min_highpass_hz, o.highpass_hz);
  q.max_noise_gain_db = o.max_noise_gain_db;
  q.order = o.highpass_order;
  return highpass_from_quiet_part(samples, sample_rate_hz, q);
}

std::vector<ImpactOnset> detect_impact_onsets(const io::AudioTrack& track,
                                              const OnsetOptions& options) {
  return detect_impact_onsets(track.samples, track.sample_rate_hz, track.t_start_s, options);
}

namespace {

// The detector with the high-pass at `cutoff_hz` (0: none).
std::vector<ImpactOnset> detect_at_cutoff(const std::vector<float>& samples, int sample_rate_hz,
                                          double t_start_s, const OnsetOptions& o,
                                          double cutoff_hz) {
  const int fs = sample_rate_hz;
  const int64_t window = ms_to_samples(o.window_ms, fs);
  const int64_t hop = ms_to_samples(o.hop_ms, fs);
  const int64_t n = static_cast<int64_t>(samples.size());
  if (n < window) return {};

  const std::vector<float> y =
      cutoff_hz > 0.0 ? highpass_butterworth(samples, fs, cutoff_hz, o.highpass_order) : samples;
  const PowerIndex power(y);

  // Frame k covers samples [k·hop, k·hop + window).
  const int64_t frames = 1 + (n - window) / hop;
  std::vector<double> level_db(frames);
  for (int64_t k = 0; k < frames; ++k)
    level_db[k] = power_db(power.mean(k * hop, k * hop + window));
  const int64_t floor_span = std::max<int64_t>(1, std::llround(o.floor_window_s * 1e3 / o.hop_ms));
  const LevelBackground background = level_background(level_db, floor_span, o.floor_percentile);
  const std::vector<double>& floor_db = background.floor_db;
  // A fluctuating background (wind, babble) needs a larger rise than steady hiss.
  auto threshold_at = [&](int64_t k) {
    return std::max(o.threshold_db, o.spread_factor * background.spread_db[k]);
  };

  // Novelty: the rise over the background, the larger of the floor and the
  // median level of the last rise_window_ms (frames that do not overlap this
  // one). A slow swell raises that median with it; a sudden impact does not.
  const int64_t rise = std::max<int64_t>(1, std::llround(o.rise_window_ms / o.hop_ms));
  const int64_t overlap = (window + hop - 1) / hop;  // frames sharing samples with this one
  // A sound that climbs out of the background to climb_db above it within
  // climb_window_ms is an impact too, however it climbs: two bodies landing
  // a few ms apart climb in steps, a soft body's thump rises over its
  // contact, a low tone's envelope swings on the way up. The background then
  // is the quietest the level was over that window (a 5-frame running median
  // of it, so one quiet frame of noise does not count), as long as that was
  // the background itself: inside a louder sound's ringing only a sudden rise
  // counts.
  constexpr int64_t kQuietRun = 5;
  std::vector<double> settled_db(frames);
  std::vector<double> recent;
  for (int64_t k = 0; k < frames; ++k) {
    recent.assign(level_db.begin() + std::max<int64_t>(0, k - kQuietRun + 1),
                  level_db.begin() + k + 1);
    settled_db[k] = percentile_of(recent, 50.0);
  }
  const int64_t climb = std::max<int64_t>(1, std::llround(o.climb_window_ms / o.hop_ms));
  std::vector<double> novelty_db(frames);
  for (int64_t k = 0; k < frames; ++k) {
    double reference_db = floor_db[k];
    const int64_t lo = std::max<int64_t>(0, k - overlap - rise + 1), hi = k - overlap + 1;
    if (hi > lo) {
      recent.assign(level_db.begin() + lo, level_db.begin() + hi);
      double recent_db = percentile_of(recent, 50.0);
      if (o.climb_db > 0 && level_db[k] >= floor_db[k] + o.climb_db) {
        const int64_t from = std::max<int64_t>(0, k - overlap - climb + 1);
        const double quietest_db =
            *std::min_element(settled_db.begin() + from, settled_db.begin() + hi);
        if (quietest_db <= floor_db[k] + o.climb_quiet_db)
          recent_db = std::min(recent_db, quietest_db);
      }
      reference_db = std::max(reference_db, recent_db);
    }
    novelty_db[k] = level_db[k] - reference_db;
  }

  const int64_t envelope = ms_to_samples(o.envelope_ms, fs);
  auto envelope_power = [&](int64_t i) {
    const int64_t lo = i - envelope / 2;
    return power.mean(lo, lo + envelope);
  };
  const int64_t clip_tail = ms_to_samples(5.0, fs);
  const int64_t gap = ms_to_samples(o.onset_gap_ms, fs);

  std::vector<ImpactOnset> candidates;
  for (int64_t k = 0; k < frames;) {
    if (novelty_db[k] < threshold_at(k)) {
      ++k;
      continue;
    }
    const int64_t run_begin = k;
    const double run_threshold_db = threshold_at(k);
    while (k < frames && novelty_db[k] >= run_threshold_db) ++k;
    const int64_t run_end = k;  // exclusive
    int64_t peak_frame = run_begin;
    for (int64_t j = run_begin; j < run_end; ++j)
      if (level_db[j] > level_db[peak_frame]) peak_frame = j;
    if (level_db[peak_frame] < o.min_peak_dbfs) continue;
    const double floor_here_db = floor_db[run_begin];

    // Peak of the fine envelope within the run, then back to the threshold crossing.
    const int64_t search_end = std::min(n, (run_end - 1) * hop + window);
    int64_t peak_sample = run_begin * hop;
    double peak_power = -1.0;
    for (int64_t i = run_begin * hop; i < search_end; ++i) {
      const double p = envelope_power(i);
      if (p > peak_power) {
        peak_power = p;
        peak_sample = i;
      }
    }
    const double peak_db = power_db(peak_power);
    const double threshold_db =
        floor_here_db + std::max(o.onset_margin_db, o.onset_fraction * (peak_db - floor_here_db));
    const double threshold_power = std::pow(10.0, threshold_db / 10.0);
    const int64_t earliest = std::max<int64_t>(0, (run_begin - rise) * hop);
    // Walk back over the rise; dips shorter than onset_gap_ms (the envelope of
    // a low tone between its half cycles) do not end it.
    int64_t onset = peak_sample;
    for (int64_t i = peak_sample - 1, below = 0; i >= earliest && below < gap; --i) {
      if (envelope_power(i) >= threshold_power) {
        onset = i;
        below = 0;
      } else {
        ++below;
      }
    }

    ImpactOnset c;
    c.onset_sample = onset;
    c.t_onset_s = sample_time_s(onset, fs, t_start_s);
    c.t_peak_s = sample_time_s(peak_sample, fs, t_start_s);
    c.strength_db = level_db[peak_frame] - floor_here_db;
    c.floor_dbfs = floor_here_db;
    c.highpass_hz = cutoff_hz;
    const double rise_ms = 1e3 * static_cast<double>(peak_sample - onset) / fs;
    c.confidence = logistic((c.strength_db - run_threshold_db - 6.0) / 3.0) /
                   (1.0 + (rise_ms / o.sharp_rise_ms) * (rise_ms / o.sharp_rise_ms));
    for (int64_t i = onset; i < std::min(n, peak_sample + clip_tail) && !c.clipped; ++i)
      c.clipped = std::fabs(samples[i]) >= o.clip_level;
    candidates.push_back(c);
  }

  // Within min_separation_s only the strongest candidate stays.
  std::vector<size_t> order(candidates.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) {
    return candidates[a].strength_db > candidates[b].strength_db;
  });
  std::vector<ImpactOnset> kept;
  for (size_t i : order) {
    const ImpactOnset& c = candidates[i];
    const bool near_stronger = std::any_of(kept.begin(), kept.end(), [&](const ImpactOnset& k) {
      return std::fabs(k.t_onset_s - c.t_onset_s) < o.min_separation_s;
    });
    if (!near_stronger) kept.push_back(c);
  }
  std::sort(kept.begin(), kept.end(),
            [](const ImpactOnset& a, const ImpactOnset& b) { return a.t_onset_s < b.t_onset_s; });
  return kept;
}

}  // namespace

std::vector<ImpactOnset> detect_impact_onsets(const std::vector<float>& samples, int sample_rate_hz,
                                              double t_start_s, const OnsetOptions& o) {
  validate(o, sample_rate_hz);
  return detect_impact_onsets_below(samples, sample_rate_hz, t_start_s, o,
                                    chosen_highpass_hz(samples, sample_rate_hz, o));
}

namespace {
void add_above_cutoff(const std::vector<float>& samples, int sample_rate_hz, double t_start_s,
                      const OnsetOptions& o, std::vector<ImpactOnset>& out);
void add_band_onsets(const std::vector<float>& samples, int sample_rate_hz, double t_start_s,
                     const OnsetOptions& o, double lowest_band_hz, std::vector<ImpactOnset>& out);
}  // namespace

std::vector<ImpactOnset> detect_impact_onsets_below(const std::vector<float>& samples,
                                                    int sample_rate_hz, double t_start_s,
                                                    const OnsetOptions& o, double cutoff_hz) {
  validate(o, sample_rate_hz);
  std::vector<ImpactOnset> out = detect_at_cutoff(samples, sample_rate_hz, t_start_s, o, cutoff_hz);
  if (cutoff_hz < o.highpass_hz) add_above_cutoff(samples, sample_rate_hz, t_start_s, o, out);
  // A fixed cutoff is the user's word that nothing below it is an impact.
  const double lowest_band_hz = o.highpass == HighpassChoice::kFixed ? cutoff_hz : 0.0;
  if (o.band_onsets) add_band_onsets(samples, sample_rate_hz, t_start_s, o, lowest_band_hz, out);
  return out;
}

namespace {

void add_above_cutoff(const std::vector<float>& samples, int sample_rate_hz, double t_start_s,
                      const OnsetOptions& o, std::vector<ImpactOnset>& out) {
  // A lower cutoff adds the impacts heard mostly below highpass_hz. Those
  // the highpass_hz filter finds too keep its onset: without the slow low
  // band the rise is steeper and the onset placed as the fixed detector
  // always placed it; and none the fixed detector finds is lost.
  const std::vector<ImpactOnset> high =
      detect_at_cutoff(samples, sample_rate_hz, t_start_s, o, o.highpass_hz);
  for (ImpactOnset& c : out) {
    const ImpactOnset* same = nullptr;
    for (const ImpactOnset& h : high)
      if (std::fabs(h.t_onset_s - c.t_onset_s) < o.min_separation_s &&
          (!same ||
           std::fabs(h.t_onset_s - c.t_onset_s) < std::fabs(same->t_onset_s - c.t_onset_s)))
        same = &h;
    if (same) c = *same;
  }
  for (const ImpactOnset& h : high)
    if (std::none_of(out.begin(), out.end(), [&](const ImpactOnset& c) {
          return std::fabs(h.t_onset_s - c.t_onset_s) < o.min_separation_s;
        }))
      out.push_back(h);
  std::sort(out.begin(), out.end(),
            [](const ImpactOnset& a, const ImpactOnset& b) { return a.t_onset_s < b.t_onset_s; });
  out.erase(std::unique(out.begin(), out.end(),
                        [](const ImpactOnset& a, const ImpactOnset& b) {
                          return a.onset_sample == b.onset_sample;
                        }),
            out.end());
}

// The band candidates no whole-band onset explains, as onsets of their own
// (an impact the whole band finds keeps the whole band's, finer onset).
void add_band_onsets(const std::vector<float>& samples, int sample_rate_hz, double t_start_s,
                     const OnsetOptions& o, double lowest_band_hz, std::vector<ImpactOnset>& out) {
  const std::vector<ImpactOnset> whole = out;
  BandOnsetOptions bands = o.bands;
  std::vector<double>& edges = bands.band_edges_hz;
  while (edges.size() > 2 && edges.front() < lowest_band_hz) edges.erase(edges.begin());
  if (edges.front() < lowest_band_hz) return;
  for (const BandOnset& b : detect_band_onsets(samples, sample_rate_hz, t_start_s, bands)) {
    if (std::any_of(whole.begin(), whole.end(), [&](const ImpactOnset& c) {
          return std::fabs(c.t_onset_s - b.t_onset_s) < o.min_separation_s;
        }))
      continue;
    ImpactOnset c;
    c.onset_sample = b.onset_sample;
    c.t_onset_s = b.t_onset_s;
    c.t_peak_s = b.t_peak_s;
    c.strength_db = b.strength_db;
    c.floor_dbfs = b.floor_dbfs;
    c.highpass_hz = b.band_low_hz;
    c.band_high_hz = b.band_high_hz;
    const double rise_ms = 1e3 * (b.t_peak_s - b.t_onset_s);
    c.confidence = logistic((b.rise_db - o.bands.threshold_db - 6.0) / 3.0) /
                   (1.0 + (rise_ms / o.sharp_rise_ms) * (rise_ms / o.sharp_rise_ms));
    const int64_t n = static_cast<int64_t>(samples.size());
    const int64_t peak = std::llround((b.t_peak_s - t_start_s) * sample_rate_hz);
    for (int64_t i = std::max<int64_t>(0, c.onset_sample); i < std::min(n, peak) && !c.clipped; ++i)
      c.clipped = std::fabs(samples[i]) >= o.clip_level;
    out.push_back(c);
  }
  std::sort(out.begin(), out.end(),
            [](const ImpactOnset& a, const ImpactOnset& b) { return a.t_onset_s < b.t_onset_s; });
}

}  // namespace

}  // namespace fbd::audio
