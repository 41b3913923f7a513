// Registration of the object's image against masks whose outline jitters as
// an automatic segmenter's does: the registered positions follow a motion of
// a fraction of a pixel per frame that the masks' centroids bury.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "fbd/vision/object_registration.h"
#include "fbd/vision/video_events.h"
#include "synthetic_clip.h"

namespace fbd::vision {
namespace {

using testing::disc_centre;
using testing::make_synthetic_clip;
using testing::SyntheticMotion;

// Each frame's mask redrawn with an outline off the disc's by up to ±2 px
// (a few random harmonics of the angle, so the centroid moves too).
void jitter_masks(std::vector<ObjectFrame>* frames, const SyntheticMotion& m, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> amp(-0.7, 0.7), phase(0, 2 * M_PI);
  for (ObjectFrame& f : *frames) {
    const cv::Point2d c = disc_centre(m, f.t_s);
    double a[4], p[4];
    for (int h = 0; h < 4; ++h) a[h] = amp(rng), p[h] = phase(rng);
    f.mask.setTo(0);
    for (int y = 0; y < f.mask.rows; ++y)
      for (int x = 0; x < f.mask.cols; ++x) {
        const double th = std::atan2(y - c.y, x - c.x);
        double dr = 0;
        for (int h = 0; h < 4; ++h) dr += a[h] * std::cos((h + 1) * th + p[h]);
        if (std::hypot(x - c.x, y - c.y) <= m.radius_px + std::clamp(dr, -2.0, 2.0))
          f.mask.at<uchar>(y, x) = 255;
      }
  }
}

// The largest error of a track after its mean error is taken out (a constant
// offset does not move a contact's time).
double spread_px(const std::vector<cv::Point2d>& p, const std::vector<cv::Point2d>& truth) {
  cv::Point2d mean(0, 0);
  for (size_t i = 0; i < p.size(); ++i) mean += (p[i] - truth[i]) / static_cast<double>(p.size());
  double worst = 0;
  for (size_t i = 0; i < p.size(); ++i) worst = std::max(worst, cv::norm(p[i] - truth[i] - mean));
  return worst;
}

SyntheticMotion slow_disc() {
  SyntheticMotion m;
  m.frames = 40;
  m.radius_px = 10;
  m.noise_dn = 2.0;
  const cv::Point2d start(70, 60), step(0.3, 0.12);  // px per frame
  m.centre = [=](double t) { return start + step * (t * m.fps); };
  return m;
}

TEST(ObjectRegistrationTest, FollowsASubPixelMotionThatJitteryMasksBury) {
  const SyntheticMotion m = slow_disc();
  auto frames = make_synthetic_clip(m);
  jitter_masks(&frames, m, 3);
  std::vector<bool> valid;
  std::vector<cv::Point2d> truth, centroids;
  for (const ObjectFrame& f : frames) {
    valid.push_back(object_in_view(f));
    truth.push_back(disc_centre(m, f.t_s));
    centroids.push_back(object_centroid(f));
  }
  const RegisteredTrack track = register_object(frames, valid);
  for (size_t i = 0; i < frames.size(); ++i) {
    EXPECT_TRUE(track.registered[i]) << "frame " << i;
    EXPECT_GT(track.correlation[i], 0.9) << "frame " << i;
  }
  EXPECT_LT(spread_px(track.positions, truth), 0.1);
  EXPECT_GT(spread_px(centroids, truth), 0.5);  // the masks bury a step of 0.3 px
}

// A plain bright disc (a ball in one strong colour) on ground with strong
// fine texture, moving by `step` px a frame; masks empty (set by the caller).
std::vector<ObjectFrame> plain_disc_on_texture(int frames, double radius_px, cv::Point2d start,
                                               cv::Point2d step) {
  cv::theRNG().state = 5;
  cv::Mat ground(120, 160, CV_8UC3);
  cv::randu(ground, 0, 255);
  cv::GaussianBlur(ground, ground, cv::Size(0, 0), 1.2);
  std::vector<ObjectFrame> out;
  for (int k = 0; k < frames; ++k) {
    ObjectFrame f;
    f.t_s = k / 240.0;
    f.bgr = ground.clone();
    const cv::Point2d c = start + step * k;
    for (int y = 0; y < f.bgr.rows; ++y)
      for (int x = 0; x < f.bgr.cols; ++x) {
        const double cover = std::clamp(radius_px + 0.5 - std::hypot(x - c.x, y - c.y), 0.0, 1.0);
        cv::Vec3b& px = f.bgr.at<cv::Vec3b>(y, x);
        const cv::Vec3d ball(40, 200, 230);
        for (int ch = 0; ch < 3; ++ch)
          px[ch] = cv::saturate_cast<uchar>(cover * ball[ch] + (1 - cover) * px[ch]);
      }
    testing::add_sensor_noise(f.bgr, 2.0);
    out.push_back(std::move(f));
  }
  return out;
}

TEST(ObjectRegistrationTest, FollowsTheBodyNotTheGroundItsMaskSweeps) {
  // A body that moves less than its size over the window: an automatic mask
  // then covers the whole stretch it sweeps, the same in every frame. With
  // that mask as the template the textured ground in it holds the match
  // back; keeping only the pixels that move with the body follows it.
  // (On the independent generator's far balls and blocks the whole mask's
  // track moved a fifth of the truth.)
  const cv::Point2d start(70, 50), step(0.05, 0.15);  // 6 px down over 40 frames
  auto frames = plain_disc_on_texture(40, 6.0, start, step);
  cv::Mat swept = cv::Mat::zeros(frames[0].bgr.size(), CV_8UC1);
  for (size_t k = 0; k < frames.size(); ++k)
    cv::circle(swept, start + step * static_cast<double>(k), 8, 255, cv::FILLED);
  std::vector<bool> valid;
  std::vector<cv::Point2d> truth;
  for (size_t k = 0; k < frames.size(); ++k) {
    frames[k].mask = swept.clone();
    valid.push_back(object_in_view(frames[k]));
    truth.push_back(start + step * static_cast<double>(k));
  }
  auto travelled = [&](const RegisteredTrack& t) {
    return cv::norm(t.positions.back() - t.positions.front());
  };
  const double truth_px = cv::norm(truth.back() - truth.front());
  const RegisteredTrack track = register_object(frames, valid);
  EXPECT_NEAR(travelled(track), truth_px, 0.1 * truth_px);
  EXPECT_LT(spread_px(track.positions, truth), 0.35);
  RegistrationOptions whole_mask;
  whole_mask.layer_rounds = 0;
  const RegisteredTrack held = register_object(frames, valid, whole_mask);
  // Measured: the whole mask follows 81 % of the way, 0.6 px off at worst.
  EXPECT_LT(travelled(held), 0.9 * truth_px);
  EXPECT_GT(spread_px(held.positions, truth), 0.5);
}

// The error of the event nearest the contact (infinite when there is none).
double nearest_error_s(const VideoEventResult& r, double t_s) {
  double best = std::numeric_limits<double>::infinity();
  for (const VideoEvent& ev : r.events) best = std::min(best, std::abs(ev.t_video_s - t_s));
  return best;
}

TEST(ObjectRegistrationTest, ASlowBounceUnderJitteryMasksIsTimed) {
  // A far ball at 240 fps: 0.5 px per frame into the floor, 0.4 px out. On
  // the masks' centroids the stage finds nothing or a time 1.6 ms off on
  // these seeds (measured); on the registered image within a twentieth of a
  // frame.
  for (uint32_t seed = 1; seed <= 4; ++seed) {
    SyntheticMotion m;
    m.frames = 48;
    m.radius_px = 10;
    m.noise_dn = 2.0;
    m.seed = seed;
    m.t_contact_s = 24.4 / m.fps;
    m.v_in_px_s = cv::Point2d(0.1, 0.5) * m.fps;
    m.v_out_px_s = cv::Point2d(0.1, -0.4) * m.fps;
    auto frames = make_synthetic_clip(m);
    jitter_masks(&frames, m, seed);
    VideoEventOptions refined, plain;
    plain.refine_positions = false;
    const VideoEventResult r = detect_video_events(frames, refined);
    ASSERT_EQ(r.events.size(), 1u) << "seed " << seed << ": " << r.reason;
    const double err_s = nearest_error_s(r, m.t_contact_s);
    EXPECT_LT(err_s, 0.25e-3) << "seed " << seed;
    EXPECT_LT(err_s, nearest_error_s(detect_video_events(frames, plain), m.t_contact_s))
        << "seed " << seed;
  }
}

TEST(ObjectRegistrationTest, RefineMotionRecoversAShiftAndATurn) {
  // A textured blob, moved by a known fraction of a pixel and turned about
  // its centre, brighter by a gain and an offset: the fit lands on it from
  // a whole-pixel start.
  const cv::Point2d centre(20, 20), by(0.37, -0.21);
  const double turn = 0.05;
  auto blob = [&](double u, double v) {
    return 100 * std::exp(-((u - 20) * (u - 20) + (v - 20) * (v - 20)) / 60.0) *
           (1 + 0.5 * std::sin(0.6 * u) * std::cos(0.5 * v));
  };
  cv::Mat image(40, 40, CV_32F), moved(40, 40, CV_32F);
  for (int y = 0; y < 40; ++y)
    for (int x = 0; x < 40; ++x) {
      image.at<float>(y, x) = static_cast<float>(blob(x, y));
      // Back to where the pixel came from: turned by −turn about the centre.
      const double u = x - by.x - centre.x, v = y - by.y - centre.y;
      const double c = std::cos(turn), s = std::sin(turn);
      moved.at<float>(y, x) =
          static_cast<float>(1.1 * blob(centre.x + c * u + s * v, centre.y - s * u + c * v) + 5);
    }
  const cv::Rect box(8, 8, 24, 24);
  RigidMotion motion;
  const double corr = refine_motion(moved, image(box), cv::Mat::ones(box.size(), CV_32F), box.tl(),
                                    centre, &motion);
  EXPECT_GT(corr, 0.999);
  EXPECT_NEAR(motion.shift.x, by.x, 0.01);
  EXPECT_NEAR(motion.shift.y, by.y, 0.01);
  EXPECT_NEAR(motion.angle_rad, turn, 0.002);
}

TEST(ObjectRegistrationTest, ANonFiniteStartIsNoMatchNotACrash) {
  cv::Mat image(40, 40, CV_32F);
  cv::randu(image, 0, 100);
  const cv::Rect box(8, 8, 24, 24);
  for (const cv::Point2d shift : {cv::Point2d(0, NAN), cv::Point2d(INFINITY, 0)}) {
    RigidMotion motion{shift, 0};
    EXPECT_EQ(refine_motion(image, image(box), cv::Mat::ones(box.size(), CV_32F), box.tl(),
                            {20, 20}, &motion),
              -1);
  }
}

TEST(ObjectRegistrationTest, FramesWithoutTheObjectAreLeftOut) {
  const SyntheticMotion m = slow_disc();
  auto frames = make_synthetic_clip(m);
  std::vector<bool> valid(frames.size(), true);
  valid[5] = false;
  frames[5].mask.setTo(0);
  const RegisteredTrack track = register_object(frames, valid);
  EXPECT_FALSE(track.registered[5]);
  EXPECT_TRUE(track.registered[4]);
  EXPECT_TRUE(track.registered[6]);
}

}  // namespace
}  // namespace fbd::vision
