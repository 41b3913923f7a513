#include "fbd/audio/impact_clip.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "fbd/core/error.h"
#include "fbd/core/seeded_draw.h"

namespace fbd::audio {
namespace {

void check_track(const io::AudioTrack& track, const char* what) {
  if (track.sample_rate_hz <= 0)
    throw_input_error(what, "audio track has no sample rate", "sample_rate_hz");
}

int64_t clip_samples(double duration_s, int rate_hz, const char* what) {
  if (!(duration_s > 0.0) || !std::isfinite(duration_s))
    throw_input_error(what, "clip duration must be positive, got " + std::to_string(duration_s),
                      "duration_s");
  return std::max<int64_t>(1, std::llround(duration_s * rate_hz));
}

struct SampleRange {
  int64_t begin = 0;  // first allowed start sample
  int64_t end = 0;    // one past the last
};

}  // namespace

ImpactClip extract_clip(const io::AudioTrack& track, double t_start_s, double duration_s) {
  check_track(track, "extract_clip");
  if (!std::isfinite(t_start_s))
    throw_input_error("extract_clip", "start time must be finite", "t_start_s");
  const int64_t length = clip_samples(duration_s, track.sample_rate_hz, "extract_clip");
  const int64_t track_size = static_cast<int64_t>(track.samples.size());

  ImpactClip clip;
  clip.sample_rate_hz = track.sample_rate_hz;
  clip.first_sample = track.sample_at(t_start_s);
  clip.t_start_s = track.time_of_sample_s(clip.first_sample);
  clip.samples.assign(static_cast<size_t>(length), 0.0f);
  const int64_t src_begin = std::clamp<int64_t>(clip.first_sample, 0, track_size);
  const int64_t src_end = std::clamp<int64_t>(clip.first_sample + length, 0, track_size);
  clip.valid_begin = src_begin - clip.first_sample;
  clip.valid_end = std::max(clip.valid_begin, src_end - clip.first_sample);
  if (src_end > src_begin)
    std::copy(track.samples.begin() + src_begin, track.samples.begin() + src_end,
              clip.samples.begin() + clip.valid_begin);
  return clip;
}

double impact_clip_start_s(double t_onset_s, const ImpactClipOptions& options) {
  return t_onset_s - options.lead_s;
}

ImpactClip extract_impact_clip(const io::AudioTrack& track, double t_onset_s,
                               const ImpactClipOptions& options) {
  if (!(options.lead_s >= 0.0) || options.lead_s >= options.duration_s)
    throw_input_error("extract_impact_clip", "lead must lie in [0, duration)", "lead_s");
  return extract_clip(track, impact_clip_start_s(t_onset_s, options), options.duration_s);
}

std::vector<double> sample_quiet_clips(const io::AudioTrack& track,
                                       const std::vector<double>& onset_times_s, int count,
                                       double duration_s, double min_gap_s, uint64_t seed) {
  check_track(track, "sample_quiet_clips");
  const int64_t length = clip_samples(duration_s, track.sample_rate_hz, "sample_quiet_clips");
  if (count < 0) throw_input_error("sample_quiet_clips", "count must not be negative", "count");
  if (!(min_gap_s >= 0.0))
    throw_input_error("sample_quiet_clips", "minimum gap must not be negative", "min_gap_s");
  const int fs = track.sample_rate_hz;
  const int64_t track_size = static_cast<int64_t>(track.samples.size());
  if (count == 0 || track_size < length) return {};

  // Allowed start samples: inside the track, minus, for each onset, every start
  // whose guarded span [start − gap, start + length + gap] would reach it. The
  // onset is compared in time, not rounded to a sample, so the gap is never short.
  std::vector<SampleRange> allowed{{0, track_size - length + 1}};
  for (double t_onset : onset_times_s) {
    if (!std::isfinite(t_onset)) continue;
    // Sample s starts at t(s); forbidden when t(s) − gap <= onset <= t(s) + dur + gap.
    const double onset_pos = (t_onset - track.t_start_s) * fs;  // in samples
    const double gap = min_gap_s * fs;
    const int64_t lo = static_cast<int64_t>(std::floor(onset_pos - gap - length));
    const int64_t hi = static_cast<int64_t>(std::ceil(onset_pos + gap)) + 1;  // exclusive
    std::vector<SampleRange> next;
    for (const SampleRange& r : allowed) {
      if (hi <= r.begin || lo >= r.end) {
        next.push_back(r);
        continue;
      }
      if (lo > r.begin) next.push_back({r.begin, lo});
      if (hi < r.end) next.push_back({hi, r.end});
    }
    allowed.swap(next);
  }
  int64_t total = 0;
  for (const SampleRange& r : allowed) total += r.end - r.begin;
  if (total <= 0) return {};

  // One draw in each of `count` equal shares of the allowed positions; when
  // there are fewer positions than clips, each position once.
  const int64_t draws = std::min<int64_t>(count, total);
  SeededDraw draw(seed);
  std::vector<double> starts;
  starts.reserve(static_cast<size_t>(draws));
  for (int64_t d = 0; d < draws; ++d) {
    const int64_t share_begin = total * d / draws;
    const int64_t share_end = total * (d + 1) / draws;
    int64_t pos = share_begin + static_cast<int64_t>(
                                    draw.next() % static_cast<uint64_t>(share_end - share_begin));
    for (const SampleRange& r : allowed) {
      if (pos < r.end - r.begin) {
        starts.push_back(track.time_of_sample_s(r.begin + pos));
        break;
      }
      pos -= r.end - r.begin;
    }
  }
  return starts;
}

}  // namespace fbd::audio
