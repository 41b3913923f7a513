// Coarse stage on tracked positions alone (no images).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "fbd/vision/collision_window.h"

namespace fbd::vision {
namespace {

struct Track {
  std::vector<cv::Point2d> p;
  std::vector<double> t;
  std::vector<bool> valid;
};

// A ball dropped under gravity (px/s²) bouncing on y = floor with restitution e.
Track bouncing(double fps, int frames, double floor_y, double e, std::vector<double>* contacts) {
  const double g = 4000.0;
  double y = 20, vy = 0, x = 30, t = 0;
  const double dt_sim = 1e-6;
  Track tr;
  double next_frame = 0;
  int k = 0;
  while (k < frames) {
    if (t >= next_frame) {
      tr.p.push_back({x, y});
      tr.t.push_back(next_frame);
      tr.valid.push_back(true);
      ++k;
      next_frame = k / fps;
    }
    vy += g * dt_sim;
    y += vy * dt_sim;
    x += 80 * dt_sim;
    if (y >= floor_y && vy > 0) {
      contacts->push_back(t);
      vy = -e * vy;
      y = floor_y;
    }
    t += dt_sim;
  }
  return tr;
}

// A far ball at 240 fps: 0.4 px a frame in, 0.25 px out, its centroid
// jittering by 0.15 px. Over three frames the bounce is lost in the jitter;
// lines through more frames find it.
TEST(CollisionWindowTest, ASlowObjectIsFoundWithLongerLines) {
  const double fps = 240, contact_s = 0.2004;
  Track tr;
  uint64_t state = 12345;
  auto jitter = [&] {  // uniform in ±0.26 px: σ ≈ 0.15 px
    state = state * 6364136223846793005ULL + 1442695040888963407ULL;
    return 0.52 * (static_cast<double>(state >> 11) / 9007199254740992.0 - 0.5);
  };
  for (int k = 0; k < 96; ++k) {
    const double t = k / fps, d = (t - contact_s) * fps;
    const double y = 100 + (d < 0 ? 0.4 * d : -0.25 * d);
    tr.p.push_back({50 + 0.05 * k + jitter(), y + jitter()});
    tr.t.push_back(t);
    tr.valid.push_back(true);
  }
  CoarseOptions three;
  three.sides = {3};
  EXPECT_TRUE(find_collision_windows(tr.p, tr.t, tr.valid, three).windows.empty());
  const CoarseResult r = find_collision_windows(tr.p, tr.t, tr.valid);
  ASSERT_EQ(r.windows.size(), 1u) << r.reason;
  EXPECT_GT(r.windows[0].side_frames, 3);
  EXPECT_NEAR(tr.t[r.windows[0].frame_after], contact_s, 1.5 / fps);
}

TEST(CollisionWindowTest, FindsEachBounceBetweenTheRightFrames) {
  std::vector<double> contacts;
  const Track tr = bouncing(240, 240, 150, 0.6, &contacts);
  ASSERT_GE(contacts.size(), 3u);
  const CoarseResult r = find_collision_windows(tr.p, tr.t, tr.valid);
  ASSERT_GE(r.windows.size(), 2u) << r.reason;
  for (size_t i = 0; i < 2; ++i) {
    const CollisionWindow& w = r.windows[i];
    EXPECT_LE(tr.t[w.frame_before], contacts[i]);
    EXPECT_GT(tr.t[w.frame_after], contacts[i]);
    EXPECT_EQ(w.frame_after, w.frame_before + 1);
    EXPECT_FALSE(w.rests_after);
  }
}

TEST(CollisionWindowTest, GravityAt30FpsIsNotAContact) {
  // At 30 fps gravity changes the velocity by g·T per frame, as much as a
  // soft contact; the score must take the steady acceleration out.
  std::vector<double> contacts;
  const Track tr = bouncing(30, 40, 150, 0.8, &contacts);
  ASSERT_GE(contacts.size(), 2u);
  const CoarseResult r = find_collision_windows(tr.p, tr.t, tr.valid);
  ASSERT_GE(r.windows.size(), 2u) << r.reason;
  for (const CollisionWindow& w : r.windows) {
    bool brackets = false;
    for (double c : contacts) brackets |= tr.t[w.frame_before] <= c && tr.t[w.frame_after] > c;
    EXPECT_TRUE(brackets) << "window " << w.frame_before << "-" << w.frame_after
                          << " holds no contact";
    // The fine stage's model of the flight where a side has too few frames.
    EXPECT_NEAR(w.steady_accel_px_s2.y, 4000.0, 40.0);
    EXPECT_NEAR(w.steady_accel_px_s2.x, 0.0, 1.0);
  }
}

TEST(CollisionWindowTest, VariableFrameRateKeepsFreeFallQuiet) {
  // Pure free fall with jittered frame times: δa stays at rounding level.
  Track tr;
  for (int k = 0; k < 40; ++k) {
    const double t = k / 120.0 + 0.001 * std::sin(1.7 * k);
    tr.t.push_back(t);
    tr.p.push_back({10 + 50 * t, 5 + 0.5 * 3000 * t * t});
    tr.valid.push_back(true);
  }
  const CoarseResult r = find_collision_windows(tr.p, tr.t, tr.valid);
  EXPECT_TRUE(r.windows.empty());
  for (double da : r.delta_a_px) EXPECT_LT(da, 1e-6);
}

// A ball that moves for only a few frames before it stops: the registered
// positions of an ffmpeg-encoded 60 fps clip of a ball 11 m away (the
// independent generator's), which speeds up to 0.7 px a frame, hits the
// ground just before frame 9, hops back by 0.2 px and rests. Its few moving
// splits all lie near the contact, so their low quantile is the contact's
// own change; the splits at rest give the jitter the threshold is for.
TEST(CollisionWindowTest, ABodyThatMovesOnlyBrieflyIsFoundWithTheRestsNoise) {
  const std::vector<double> x = {299.559, 299.601, 299.570, 299.548, 299.535, 299.536,
                                 299.531, 299.516, 299.545, 299.595, 299.623, 299.669,
                                 299.635, 299.615, 299.611, 299.588, 299.555, 299.531};
  const std::vector<double> y = {269.579, 269.576, 269.753, 269.976, 270.148, 270.298,
                                 270.805, 271.381, 272.055, 272.753, 272.572, 272.396,
                                 272.407, 272.422, 272.493, 272.575, 272.654, 272.735};
  const double contact_s = 0.1485;  // the sound's onset less its travel time
  Track tr;
  for (size_t k = 0; k < x.size(); ++k) {
    tr.p.push_back({x[k], y[k]});
    tr.t.push_back(k / 60.0);
    tr.valid.push_back(true);
  }
  const CoarseResult plain = find_collision_windows(tr.p, tr.t, tr.valid);
  EXPECT_TRUE(plain.windows.empty()) << "the moving splits' own noise level hides the contact";
  CoarseOptions with_rest;
  with_rest.rest_noise_below = 12;
  const CoarseResult r = find_collision_windows(tr.p, tr.t, tr.valid, with_rest);
  ASSERT_EQ(r.windows.size(), 1u) << r.reason;
  EXPECT_NEAR(0.5 * (tr.t[r.windows[0].frame_before] + tr.t[r.windows[0].frame_after]),
              contact_s, 1.0 / 60);
}

TEST(CollisionWindowTest, StopOnContactIsMarkedAsRest) {
  Track tr;
  for (int k = 0; k < 20; ++k) {
    const double t = k / 60.0;
    const double tc = 10.4 / 60.0;
    const double y = t < tc ? 100 - 300 * (tc - t) : 100;
    tr.t.push_back(t);
    tr.p.push_back({50, y});
    tr.valid.push_back(true);
  }
  for (int side : {6, 12}) {
    CoarseOptions o;
    o.sides = {side};
    const CoarseResult q = find_collision_windows(tr.p, tr.t, tr.valid, o);
    std::printf("side %d: %zu windows, %s\n", side, q.windows.size(), q.reason.c_str());
  }
  const CoarseResult r = find_collision_windows(tr.p, tr.t, tr.valid);
  ASSERT_EQ(r.windows.size(), 1u) << r.reason;
  EXPECT_EQ(r.windows[0].frame_before, 10);
  EXPECT_TRUE(r.windows[0].rests_after);
}

TEST(CollisionWindowTest, StillObjectHasNoEventWithAReason) {
  Track tr;
  for (int k = 0; k < 20; ++k) {
    tr.t.push_back(k / 30.0);
    tr.p.push_back({50 + 0.05 * std::sin(k), 60});
    tr.valid.push_back(true);
  }
  const CoarseResult r = find_collision_windows(tr.p, tr.t, tr.valid);
  EXPECT_TRUE(r.windows.empty());
  EXPECT_NE(r.reason.find("does not move"), std::string::npos) << r.reason;
}

TEST(CollisionWindowTest, ContactInTheLastFrameIsNotAnEvent) {
  Track tr;
  for (int k = 0; k < 12; ++k) {
    const double t = k / 240.0;
    const double tc = 10.5 / 240.0;  // only frame 11 follows the contact
    const double y = t < tc ? 100 - 900 * (tc - t) : 100 - 600 * (t - tc);
    tr.t.push_back(t);
    tr.p.push_back({50, y});
    tr.valid.push_back(true);
  }
  const CoarseResult r = find_collision_windows(tr.p, tr.t, tr.valid);
  EXPECT_TRUE(r.windows.empty());
  EXPECT_NE(r.reason.find("too few frames after"), std::string::npos) << r.reason;
}

TEST(CollisionWindowTest, RejectsTimesThatDoNotIncrease) {
  std::vector<cv::Point2d> p(5);
  std::vector<double> t = {0, 1, 1, 2, 3};
  std::vector<bool> v(5, true);
  EXPECT_THROW(find_collision_windows(p, t, v), std::exception);
}

}  // namespace
}  // namespace fbd::vision
