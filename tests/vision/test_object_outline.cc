// The outline stage on frames drawn here: a disc or a block that moves less
// than its own size over the window, so its difference masks are slivers,
// on textured grounds with sensor noise.
#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/imgproc.hpp>

#include "fbd/vision/moving_region.h"
#include "fbd/vision/object_outline.h"
#include "synthetic_clip.h"

namespace fbd::vision {
namespace {

cv::Mat noisy_ground(int rows, int cols, unsigned seed) {
  cv::theRNG().state = seed;
  cv::Mat bg(rows, cols, CV_8UC3);
  cv::randu(bg, 50, 150);
  cv::GaussianBlur(bg, bg, {5, 5}, 1.5);
  return bg;
}

double iou(const cv::Mat& a, const cv::Mat& b) {
  return a.empty() ? 0.0 : mask_iou(a, b);
}

// A ball of radius 8 sinking 0.4 px a frame for 20 frames and rising
// again: over the window it moves less than its radius, so the window's
// median holds most of it and only slivers differ.
struct SlowBall {
  std::vector<cv::Mat> frames, truth;
  std::vector<cv::Point2d> centres;
};

SlowBall slow_ball(const cv::Scalar& colour) {
  SlowBall c;
  const cv::Mat bg = noisy_ground(120, 200, 7);
  for (int k = 0; k < 40; ++k) {
    const double y = 60 + 0.4 * (k < 20 ? k : 40 - k);
    const cv::Point2d centre(100, y);
    cv::Mat f = bg.clone(), t = cv::Mat::zeros(bg.size(), CV_8UC1);
    // Drawn at 8× sub-pixel precision, as a camera sees a sub-pixel shift.
    const cv::Point p(static_cast<int>(std::lround(centre.x * 8)),
                      static_cast<int>(std::lround(centre.y * 8)));
    cv::circle(f, p, 64, colour, cv::FILLED, cv::LINE_AA, 3);
    cv::circle(t, p, 64, 255, cv::FILLED, cv::LINE_8, 3);
    testing::add_sensor_noise(f, 2.0);
    c.frames.push_back(f);
    c.truth.push_back(t);
    c.centres.push_back(centre);
  }
  return c;
}

TEST(ObjectOutline, ASlowBallGetsItsWholeOutlineInEveryFrame) {
  const SlowBall c = slow_ball(cv::Scalar(40, 190, 230));
  MovingRegionOptions without;
  without.outline.enabled = false;
  const MovingRegion partial = segment_moving_region(c.frames, 20, without);
  const MovingRegion whole = segment_moving_region(c.frames, 20);
  double sum_partial = 0, sum_whole = 0;
  int whole_good = 0;
  for (size_t k = 0; k < c.frames.size(); ++k) {
    sum_partial += iou(partial.masks[k], c.truth[k]);
    const double w = iou(whole.masks[k], c.truth[k]);
    sum_whole += w;
    if (w > 0.75) ++whole_good;
  }
  const double n = static_cast<double>(c.frames.size());
  EXPECT_LT(sum_partial / n, 0.5) << "the difference masks alone hold slivers of the ball";
  EXPECT_GT(sum_whole / n, 0.8);
  EXPECT_GE(whole_good, 36);
  // Every mask's box bounds its pixels.
  for (size_t k = 0; k < c.frames.size(); ++k) {
    if (whole.masks[k].empty()) continue;
    EXPECT_EQ(cv::countNonZero(whole.masks[k]), cv::countNonZero(whole.masks[k](whole.boxes[k])))
        << k;
    EXPECT_TRUE((whole.boxes[k] & whole.union_box) == whole.boxes[k]) << k;
  }
}

TEST(ObjectOutline, FindsTheBallWhereItsDifferenceMaskIsMissing) {
  const SlowBall c = slow_ball(cv::Scalar(200, 60, 200));
  std::vector<cv::Mat> masks(c.frames.size());
  std::vector<cv::Rect> boxes(c.frames.size());
  // Only the key frame has a mask, and only its lower half.
  const size_t key = 12;
  masks[key] = c.truth[key].clone();
  masks[key](cv::Rect(0, 0, 200, static_cast<int>(c.centres[key].y))).setTo(0);
  boxes[key] = cv::boundingRect(masks[key]);
  const OutlineResult r = outline_object(c.frames, key, masks, boxes);
  ASSERT_TRUE(r.outlined);
  EXPECT_EQ(r.reference, static_cast<int>(key));
  EXPECT_GE(r.matched, 38);
  for (size_t k = 0; k < c.frames.size(); ++k) {
    ASSERT_FALSE(masks[k].empty()) << k;
    EXPECT_GT(mask_iou(masks[k], c.truth[k]), 0.8) << k;
  }
}

TEST(ObjectOutline, RefusesACutThatRunsIntoTheGround) {
  // A body of the ground's own texture: nothing tells it from its
  // surroundings, so the cut is not trusted and the masks stay as they were.
  const cv::Mat bg = noisy_ground(120, 200, 11);
  std::vector<cv::Mat> frames;
  for (int k = 0; k < 20; ++k) {
    cv::Mat f = bg.clone();
    bg(cv::Rect(20, 20, 24, 24)).copyTo(f(cv::Rect(90, 40 + k, 24, 24)));
    frames.push_back(f);
  }
  std::vector<cv::Mat> masks(frames.size());
  std::vector<cv::Rect> boxes(frames.size());
  masks[10] = cv::Mat::zeros(bg.size(), CV_8UC1);
  masks[10](cv::Rect(90, 60, 24, 6)).setTo(255);
  boxes[10] = cv::Rect(90, 60, 24, 6);
  const cv::Mat before = masks[10].clone();
  EXPECT_FALSE(outline_object(frames, 10, masks, boxes).outlined);
  EXPECT_EQ(cv::countNonZero(masks[10] != before), 0);
  EXPECT_EQ(boxes[10], cv::Rect(90, 60, 24, 6));
  for (size_t k = 0; k < frames.size(); ++k) {
    if (k != 10) {
      EXPECT_TRUE(masks[k].empty()) << k;
    }
  }
}

TEST(ObjectOutline, OffOrWithoutAnyMaskChangesNothing) {
  const SlowBall c = slow_ball(cv::Scalar(40, 190, 230));
  std::vector<cv::Mat> masks(c.frames.size());
  std::vector<cv::Rect> boxes(c.frames.size());
  EXPECT_FALSE(outline_object(c.frames, 20, masks, boxes).outlined);
  masks[20] = c.truth[20].clone();
  boxes[20] = cv::boundingRect(masks[20]);
  OutlineOptions off;
  off.enabled = false;
  EXPECT_FALSE(outline_object(c.frames, 20, masks, boxes, off).outlined);
  for (size_t k = 0; k < c.frames.size(); ++k) EXPECT_EQ(masks[k].empty(), k != 20) << k;
}

}  // namespace
}  // namespace fbd::vision
