#include "fbd/core/time_base.h"

#include <gtest/gtest.h>

#include <cmath>

#include "fbd/core/error.h"

namespace fbd {

TEST(TimeBase, ParsesRates) {
  EXPECT_EQ(parse_rational("240"), (Rational{240, 1}));
  EXPECT_EQ(parse_rational("30000/1001"), (Rational{30000, 1001}));
  EXPECT_EQ(parse_rational("29.97"), (Rational{2997, 100}));
  EXPECT_THROW(parse_rational("fast"), Error);
  EXPECT_THROW(parse_rational("30/0"), Error);
  EXPECT_THROW(parse_rational("30/1x"), Error);
}

TEST(TimeBase, FrameTimesDoNotDriftOverLongClips) {
  // Accumulating 1/240 s a million times drifts; the integer form must not.
  const Rational fps{240, 1};
  const int64_t n = 1'000'000;
  double accumulated = 0;
  for (int64_t i = 0; i < n; ++i) accumulated += 1.0 / 240.0;
  const double exact = frame_time_s(n, fps);
  EXPECT_DOUBLE_EQ(exact, n / 240.0);
  EXPECT_GT(std::abs(accumulated - n / 240.0), std::abs(exact - n / 240.0));
  // NTSC rate: frame 30000 of 30000/1001 fps is exactly 1001 s.
  EXPECT_DOUBLE_EQ(frame_time_s(30000, Rational{30000, 1001}), 1001.0);
}

TEST(TimeBase, PtsRoundTripsAndHandlesNegativeValues) {
  const Rational tb{1, 90000};
  for (int64_t pts : {int64_t{0}, int64_t{1}, int64_t{-1024}, int64_t{123456789012}}) {
    EXPECT_EQ(seconds_to_pts(pts_to_seconds(pts, tb), tb), pts);
  }
  EXPECT_DOUBLE_EQ(pts_to_seconds(-1024, Rational{1, 48000}), -1024.0 / 48000.0);
}

TEST(TimeBase, FrameToSampleIndexIsExactAtCommonRates) {
  // 240 fps and 48 kHz: every frame starts on sample 200·n.
  for (int64_t n : {0, 1, 7, 239, 240, 100000}) {
    EXPECT_EQ(sample_index(frame_time_s(n, {240, 1}), 48000), 200 * n);
  }
  EXPECT_EQ(sample_index(0.5, 48000, 0.25), 12000);
  EXPECT_DOUBLE_EQ(sample_time_s(12000, 48000, 0.25), 0.5);
}

TEST(FrameTimeline, NearestAndPrecedingFramesOnVariableRate) {
  FrameTimeline tl({0.0, 0.004, 0.010, 0.011, 0.020});
  EXPECT_EQ(tl.nearest_frame(0.0052), 1u);
  EXPECT_EQ(tl.nearest_frame(0.0108), 3u);
  EXPECT_EQ(tl.nearest_frame(-1.0), 0u);
  EXPECT_EQ(tl.nearest_frame(5.0), 4u);
  EXPECT_EQ(tl.frame_at_or_before(0.0105), 2);
  EXPECT_EQ(tl.frame_at_or_before(-0.001), -1);
  EXPECT_DOUBLE_EQ(tl.median_period_s(), 0.006);
  EXPECT_THROW(FrameTimeline({0.0, 0.2, 0.1}), Error);
}

}  // namespace fbd
