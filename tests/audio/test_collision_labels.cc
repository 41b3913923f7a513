// Collision-frame labels: frame n is labelled when [T(n-1), T(n+1)] holds an onset.
#include <gtest/gtest.h>

#include "fbd/audio/collision_labels.h"
#include "fbd/core/error.h"

namespace fbd::audio {
namespace {

std::vector<double> frames_240(int n, double t0) {
  std::vector<double> t(n);
  for (int i = 0; i < n; ++i) t[i] = frame_time_s(i, Rational{240, 1}, t0);
  return t;
}

std::vector<size_t> ones(const std::vector<uint8_t>& labels) {
  std::vector<size_t> out;
  for (size_t i = 0; i < labels.size(); ++i)
    if (labels[i]) out.push_back(i);
  return out;
}

TEST(CollisionLabels, At240FpsAnOnsetBetweenFramesLabelsTheTwoAroundIt) {
  const auto t = frames_240(120, 0.0);
  // 0.1234 s lies between frame 29 (0.12083 s) and frame 30 (0.125 s).
  EXPECT_EQ(ones(collision_frame_labels(t, {0.1234})), (std::vector<size_t>{29, 30}));
  // Exactly on frame 30: frames 29, 30 and 31 all have it in their window.
  EXPECT_EQ(ones(collision_frame_labels(t, {30.0 / 240.0})), (std::vector<size_t>{29, 30, 31}));
  // Two onsets, order free; one outside the clip adds nothing.
  EXPECT_EQ(ones(collision_frame_labels(t, {0.402, 0.1234, 5.0})),
            (std::vector<size_t>{29, 30, 96, 97}));
  EXPECT_EQ(collision_frames(t, 0.1234), (std::vector<size_t>{29, 30}));
  // The FrameTimeline overload agrees.
  EXPECT_EQ(collision_frame_labels(FrameTimeline(t), {0.1234}),
            collision_frame_labels(t, {0.1234}));
}

TEST(CollisionLabels, FirstAndLastFramesExtendTheNeighbouringPeriod) {
  const auto t = frames_240(10, 1.0);  // 1.0 .. 1.0375
  // Before frame 0 but within one period: window of frame 0 is [T0 - p, T1].
  EXPECT_EQ(ones(collision_frame_labels(t, {1.0 - 0.5 / 240})), (std::vector<size_t>{0}));
  EXPECT_TRUE(ones(collision_frame_labels(t, {1.0 - 1.5 / 240})).empty());
  EXPECT_EQ(ones(collision_frame_labels(t, {t[9] + 0.5 / 240})), (std::vector<size_t>{9}));
  EXPECT_TRUE(ones(collision_frame_labels(t, {t[9] + 1.5 / 240})).empty());
  const FrameWindow w0 = collision_window_of_frame(t, 0);
  EXPECT_NEAR(w0.t_begin_s, 1.0 - 1.0 / 240, 1e-12);
  EXPECT_NEAR(w0.t_end_s, t[1], 1e-15);
  EXPECT_THROW(collision_window_of_frame(t, 10), Error);
}

TEST(CollisionLabels, VariableFrameRateUsesTheRealNeighbours) {
  // 30 fps, then a dropped frame (66 ms gap), then 60 fps.
  const std::vector<double> t = {0.000, 0.0333, 0.0667, 0.1333, 0.1500, 0.1667, 0.1833};
  // 0.10 s lies in the gap between frames 2 and 3: both are labelled, nothing else.
  EXPECT_EQ(ones(collision_frame_labels(t, {0.10})), (std::vector<size_t>{2, 3}));
  // 0.14 s: between 3 and 4 -> frames 3, 4; frame 2's window [0.0333, 0.1333] misses it.
  EXPECT_EQ(ones(collision_frame_labels(t, {0.14})), (std::vector<size_t>{3, 4}));
  // The last frame's window reaches one 60 fps period past it.
  EXPECT_EQ(ones(collision_frame_labels(t, {0.19})), (std::vector<size_t>{6}));
  EXPECT_TRUE(ones(collision_frame_labels(t, {0.21})).empty());
}

TEST(CollisionLabels, BadFrameTimesAreInputErrors) {
  try {
    collision_frame_labels(std::vector<double>{0.0, 0.1, 0.1}, {0.05});
    FAIL() << "no exception";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kInput);
    EXPECT_NE(std::string(e.what()).find("frame 2"), std::string::npos);
  }
  EXPECT_TRUE(collision_frame_labels(std::vector<double>{}, {0.1}).empty());
  EXPECT_EQ(collision_frame_labels(std::vector<double>{0.5}, {0.5}), (std::vector<uint8_t>{1}));
  EXPECT_EQ(collision_frame_labels(std::vector<double>{0.5}, {0.6}), (std::vector<uint8_t>{0}));
}

}  // namespace
}  // namespace fbd::audio
