// Impact and quiet clips: sample alignment, padding, and the no-impact rule.
#include <gtest/gtest.h>

#include <cmath>

#include "fbd/audio/impact_clip.h"
#include "fbd/core/error.h"
#include "signals.h"

namespace fbd::audio {
namespace {

using namespace fbd::audio::testing;

// A ramp makes each sample name its own index.
io::AudioTrack ramp_track(size_t n, double t_start_s) {
  std::vector<float> x(n);
  for (size_t i = 0; i < n; ++i) x[i] = static_cast<float>(i + 1);
  return make_track(x, t_start_s);
}

TEST(ImpactClip, ExtractsExactSamplesOnTheTrackGrid) {
  const io::AudioTrack track = ramp_track(48000, 2.0);
  // 0.1 s + 0.3 samples after the start: the nearest sample is 4800.
  const ImpactClip clip = extract_clip(track, 2.1 + 0.3 / kRateHz, 0.010);
  ASSERT_EQ(clip.samples.size(), 480u);
  EXPECT_EQ(clip.first_sample, 4800);
  EXPECT_DOUBLE_EQ(clip.t_start_s, track.time_of_sample_s(4800));
  EXPECT_EQ(clip.sample_rate_hz, kRateHz);
  for (size_t j = 0; j < clip.samples.size(); ++j) ASSERT_EQ(clip.samples[j], 4801.0f + j);
  EXPECT_EQ(clip.valid_begin, 0);
  EXPECT_EQ(clip.valid_end, 480);
  EXPECT_NEAR(clip.duration_s(), 0.010, 1e-12);
}

TEST(ImpactClip, ZeroPaddedPastEitherEnd) {
  const io::AudioTrack track = ramp_track(1000, 0.0);
  const ImpactClip tail = extract_clip(track, 990.0 / kRateHz, 20.0 / kRateHz);
  ASSERT_EQ(tail.samples.size(), 20u);
  EXPECT_EQ(tail.valid_begin, 0);
  EXPECT_EQ(tail.valid_end, 10);
  for (size_t j = 0; j < 10; ++j) EXPECT_EQ(tail.samples[j], 991.0f + j);
  for (size_t j = 10; j < 20; ++j) EXPECT_EQ(tail.samples[j], 0.0f);

  const ImpactClip head = extract_clip(track, -5.0 / kRateHz, 10.0 / kRateHz);
  EXPECT_EQ(head.first_sample, -5);
  EXPECT_EQ(head.valid_begin, 5);
  for (size_t j = 0; j < 5; ++j) EXPECT_EQ(head.samples[j], 0.0f);
  for (size_t j = 5; j < 10; ++j) EXPECT_EQ(head.samples[j], static_cast<float>(j - 4));

  const ImpactClip outside = extract_clip(track, 1.0, 0.001);
  EXPECT_EQ(outside.valid_begin, outside.valid_end);
  for (float v : outside.samples) EXPECT_EQ(v, 0.0f);
}

TEST(ImpactClip, ImpactClipIsTwoThirtyFpsPeriodsWithTheOnsetAfterTheLead) {
  const io::AudioTrack track = ramp_track(48000, 0.5);
  const double onset_s = 0.5 + 20000.0 / kRateHz;
  const ImpactClip clip = extract_impact_clip(track, onset_s);
  EXPECT_EQ(clip.samples.size(), 3200u);  // 66.67 ms at 48 kHz
  const int64_t onset_in_clip = track.sample_at(onset_s) - clip.first_sample;
  EXPECT_EQ(onset_in_clip, 480);  // 10 ms lead
  EXPECT_EQ(clip.samples[onset_in_clip], 20001.0f);
  ImpactClipOptions o;
  o.lead_s = 0.070;
  EXPECT_THROW(extract_impact_clip(track, onset_s, o), Error);
  EXPECT_THROW(extract_clip(track, 0.6, 0.0), Error);
  io::AudioTrack no_rate;
  EXPECT_THROW(extract_clip(no_rate, 0.0, 0.01), Error);
}

TEST(QuietClips, NeverComeNearAnOnsetAndStayInsideTheTrack) {
  const io::AudioTrack track = ramp_track(2 * kRateHz, 1.0);  // [1, 3) s
  const std::vector<double> onsets = {1.2, 1.9, 1.95, 2.7};
  const double duration = kImpactClipDurationS, gap = 0.05;
  for (uint64_t seed : {1ull, 2ull, 99ull}) {
    const auto starts = sample_quiet_clips(track, onsets, 20, duration, gap, seed);
    ASSERT_EQ(starts.size(), 20u);
    for (size_t i = 0; i < starts.size(); ++i) {
      const double s = starts[i];
      if (i > 0) {
        EXPECT_GT(s, starts[i - 1]);
      }
      EXPECT_GE(s, track.t_start_s);
      EXPECT_LE(s + duration, track.t_start_s + track.duration_s() + 1e-9);
      // On the sample grid.
      EXPECT_NEAR(s, track.time_of_sample_s(track.sample_at(s)), 1e-9);
      for (double t : onsets) EXPECT_TRUE(t < s - gap || t > s + duration + gap) << s << " " << t;
      const ImpactClip clip = extract_clip(track, s, duration);
      EXPECT_EQ(clip.valid_end - clip.valid_begin, static_cast<int64_t>(clip.samples.size()));
    }
    EXPECT_EQ(starts, sample_quiet_clips(track, onsets, 20, duration, gap, seed));
  }
  EXPECT_NE(sample_quiet_clips(track, onsets, 5, duration, gap, 1),
            sample_quiet_clips(track, onsets, 5, duration, gap, 2));
  // Spread: one draw per equal share, so both halves of the allowed time get some.
  const auto spread = sample_quiet_clips(track, {}, 4, duration, 0.0, 3);
  ASSERT_EQ(spread.size(), 4u);
  EXPECT_LT(spread[1], 2.0);
  EXPECT_GT(spread[2], 1.9);
}

TEST(QuietClips, NoRoomGivesNone) {
  const io::AudioTrack track = ramp_track(kRateHz / 10, 0.0);  // 100 ms
  EXPECT_TRUE(sample_quiet_clips(track, {0.05}, 3, kImpactClipDurationS, 0.05, 1).empty());
  EXPECT_TRUE(sample_quiet_clips(track, {}, 3, 0.2, 0.0, 1).empty());  // longer than the track
  EXPECT_TRUE(sample_quiet_clips(track, {}, 0, 0.01, 0.0, 1).empty());
  EXPECT_THROW(sample_quiet_clips(track, {}, -1, 0.01, 0.0, 1), Error);
  EXPECT_THROW(sample_quiet_clips(track, {}, 1, 0.01, -0.1, 1), Error);
}

}  // namespace
}  // namespace fbd::audio
