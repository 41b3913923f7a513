// Whole-scene metric depth anchored on impacts: synthetic network maps made
// from a known depth map by a known scale (and shift), read back at "objects".
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "fbd/core/error.h"
#include "fbd/vision/depth_map_metrics.h"
#include "fbd/vision/scene_anchor.h"

namespace fbd::vision {
namespace {

// A 12x8 scene from 2 m (top left) to 20 m (bottom right).
cv::Mat scene_depth() {
  cv::Mat d(8, 12, CV_32FC1);
  for (int r = 0; r < d.rows; ++r)
    for (int c = 0; c < d.cols; ++c) d.at<float>(r, c) = 2.0f + 18.0f * (r * 12 + c) / 95.0f;
  return d;
}

// The inverse-depth network: 1/depth = kScale·x + kShift.
constexpr double kScale = 0.5, kShift = 0.02;
cv::Mat inverse_network(const cv::Mat& depth) {
  cv::Mat x(depth.size(), CV_32FC1);
  for (int r = 0; r < depth.rows; ++r)
    for (int c = 0; c < depth.cols; ++c)
      x.at<float>(r, c) = static_cast<float>((1.0 / depth.at<float>(r, c) - kShift) / kScale);
  return x;
}

// An impact on a 3x3 object at (col, row): the network's median there and the object's depth
// times `error` (1 = FBDepth exact). An odd pixel count keeps the two medians at one pixel.
SceneAnchor anchor_at(const cv::Mat& network, const cv::Mat& depth, int col, int row,
                      double error = 1) {
  cv::Mat mask(network.size(), CV_8UC1, cv::Scalar(0));
  mask(cv::Rect(col, row, 3, 3)).setTo(255);
  return {median_in_mask(network, mask), median_in_mask(depth, mask) * error, 1.0};
}

double max_rel_error(const cv::Mat& predicted, const cv::Mat& truth) {
  double worst = 0;
  for (int r = 0; r < truth.rows; ++r)
    for (int c = 0; c < truth.cols; ++c) {
      const double t = truth.at<float>(r, c);
      worst = std::max(worst, std::abs(predicted.at<float>(r, c) - t) / t);
    }
  return worst;
}

TEST(SceneAnchor, OutputNames) {
  for (auto o : {MonocularOutput::kMetricDepth, MonocularOutput::kRelativeDepth,
                 MonocularOutput::kInverseDepth})
    EXPECT_EQ(parse_monocular_output(to_string(o)), o);
  EXPECT_EQ(to_string(MonocularOutput::kInverseDepth), "inverse");
  EXPECT_EQ(parse_monocular_output("relative"), MonocularOutput::kRelativeDepth);
  try {
    parse_monocular_output("disparity");
    FAIL() << "unknown name accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("metric, relative, inverse"), std::string::npos)
        << e.what();
  }
}

TEST(SceneAnchor, OneAnchorGivesTheScaleOfRelativeDepth) {
  const cv::Mat depth = scene_depth();
  const cv::Mat network = depth / 4.0;  // right up to a scale of 4
  const SceneAnchorFit fit =
      fit_scene_anchor(MonocularOutput::kRelativeDepth, {anchor_at(network, depth, 5, 3)});
  ASSERT_TRUE(fit.ok()) << fit.reason;
  EXPECT_NEAR(fit.scale, 4.0, 1e-5);
  EXPECT_EQ(fit.shift, 0.0);
  EXPECT_EQ(fit.anchors_used, 1u);
  EXPECT_EQ(fit.outliers, 0u);
  EXPECT_NEAR(fit.median_rel_residual, 0, 1e-6);
  const cv::Mat metric = apply_scene_anchor(fit, network);
  ASSERT_EQ(metric.type(), CV_32FC1);
  ASSERT_EQ(metric.size(), depth.size());
  EXPECT_LT(max_rel_error(metric, depth), 1e-5);
}

TEST(SceneAnchor, ThreeAnchorsGiveScaleAndShiftOfInverseDepth) {
  const cv::Mat depth = scene_depth();
  const cv::Mat network = inverse_network(depth);
  const std::vector<SceneAnchor> anchors = {anchor_at(network, depth, 0, 0),
                                            anchor_at(network, depth, 6, 3),
                                            anchor_at(network, depth, 9, 5)};
  const SceneAnchorFit fit = fit_scene_anchor(MonocularOutput::kInverseDepth, anchors);
  ASSERT_TRUE(fit.ok()) << fit.reason;
  EXPECT_NEAR(fit.scale, kScale, 1e-4);
  EXPECT_NEAR(fit.shift, kShift, 1e-5);
  EXPECT_EQ(fit.anchors_used, 3u);
  EXPECT_EQ(fit.outliers, 0u);
  for (double w : fit.weights) EXPECT_GT(w, 0.99);
  EXPECT_LT(max_rel_error(apply_scene_anchor(fit, network), depth), 1e-4);

  // Scale alone (as from one anchor) is exact at the anchor only: the map is not.
  const SceneAnchorFit one = fit_scene_anchor(MonocularOutput::kInverseDepth, {anchors[1]});
  ASSERT_TRUE(one.ok()) << one.reason;
  EXPECT_EQ(one.shift, 0.0);
  EXPECT_NEAR(one.scale * anchors[1].network_value, 1 / anchors[1].depth_m, 1e-9);
  EXPECT_GT(max_rel_error(apply_scene_anchor(one, network), depth), 0.1);

  // Two anchors the network cannot tell apart give no shift either.
  const SceneAnchorFit same =
      fit_scene_anchor(MonocularOutput::kInverseDepth, {anchors[1], anchors[1]});
  ASSERT_TRUE(same.ok()) << same.reason;
  EXPECT_EQ(same.shift, 0.0);
  EXPECT_NEAR(same.scale, one.scale, 1e-9);
}

// Four impacts within 2 % and one wrong by 3x, too far or too near.
TEST(SceneAnchor, OneGrossOutlierAmongFiveDoesNotPullTheScale) {
  const cv::Mat depth = scene_depth();
  const cv::Mat network = depth / 4.0;
  for (double wrong : {3.0, 1.0 / 3.0}) {
    const std::vector<SceneAnchor> anchors = {
        anchor_at(network, depth, 0, 0, 1.02), anchor_at(network, depth, 3, 2, 0.98),
        anchor_at(network, depth, 6, 3, wrong), anchor_at(network, depth, 9, 1, 1.01),
        anchor_at(network, depth, 9, 5, 0.99)};
    const SceneAnchorFit fit = fit_scene_anchor(MonocularOutput::kRelativeDepth, anchors);
    ASSERT_TRUE(fit.ok()) << fit.reason;
    EXPECT_NEAR(fit.scale, 4.0, 0.04) << "wrong by " << wrong;
    EXPECT_EQ(fit.outliers, 1u);
    EXPECT_LT(fit.weights[2], 0.1);
    for (size_t i : {0, 1, 3, 4}) EXPECT_GT(fit.weights[i], 0.9);
    EXPECT_LT(fit.median_rel_residual, 0.025);
    EXPECT_NEAR(std::abs(fit.rel_residuals[2]), std::abs(1 / wrong - 1), 0.05);

    // Plain least squares over the same relative residuals is pulled by the near one.
    double sq = 0, sqq = 0;
    for (const auto& a : anchors) {
      const double q = a.network_value / a.depth_m;
      sq += q;
      sqq += q * q;
    }
    if (wrong < 1) {
      EXPECT_GT(std::abs(sq / sqq - 4.0), 0.4);
    }
  }
}

TEST(SceneAnchor, OneGrossOutlierAmongFiveDoesNotPullInverseDepth) {
  const cv::Mat depth = scene_depth();
  const cv::Mat network = inverse_network(depth);
  for (double wrong : {3.0, 1.0 / 3.0}) {
    const std::vector<SceneAnchor> anchors = {
        anchor_at(network, depth, 0, 0, 1.02), anchor_at(network, depth, 3, 2, 0.98),
        anchor_at(network, depth, 6, 3, wrong), anchor_at(network, depth, 9, 1, 1.01),
        anchor_at(network, depth, 9, 5, 0.99)};
    const SceneAnchorFit fit = fit_scene_anchor(MonocularOutput::kInverseDepth, anchors);
    ASSERT_TRUE(fit.ok()) << fit.reason;
    EXPECT_EQ(fit.outliers, 1u) << "wrong by " << wrong;
    EXPECT_LT(fit.weights[2], 0.1);
    EXPECT_LT(max_rel_error(apply_scene_anchor(fit, network), depth), 0.05) << "wrong by " << wrong;
  }
}

TEST(SceneAnchor, UnusableAnchorsAreLeftOut) {
  const cv::Mat depth = scene_depth();
  const cv::Mat network = depth / 4.0;
  const SceneAnchor good = anchor_at(network, depth, 5, 3);
  const SceneAnchorFit fit =
      fit_scene_anchor(MonocularOutput::kRelativeDepth,
                       {{good.network_value, 0, 1}, good, {-1, 5, 1}, {good.network_value, 50, 0}});
  ASSERT_TRUE(fit.ok()) << fit.reason;
  EXPECT_EQ(fit.anchors_used, 1u);
  EXPECT_NEAR(fit.scale, 4.0, 1e-5);
  ASSERT_EQ(fit.weights.size(), 4u);
  EXPECT_EQ(fit.weights[0], 0.0);
  EXPECT_GT(fit.weights[1], 0.99);
  EXPECT_EQ(fit.weights[2], 0.0);
  EXPECT_EQ(fit.weights[3], 0.0);
  EXPECT_TRUE(std::isnan(fit.rel_residuals[3]));
}

TEST(SceneAnchor, NoFitGivesAReason) {
  const double nan = std::nan("");
  const std::vector<std::vector<SceneAnchor>> cases = {
      {},           {{0, 5, 1}},   {{2, 0, 1}},   {{2, -5, 1}},
      {{-2, 5, 1}}, {{nan, 5, 1}}, {{2, nan, 1}}, {{2, 5, 0}},
      {{2, 5, -1}}};
  for (auto output : {MonocularOutput::kMetricDepth, MonocularOutput::kRelativeDepth,
                      MonocularOutput::kInverseDepth})
    for (size_t i = 0; i < cases.size(); ++i) {
      const SceneAnchorFit fit = fit_scene_anchor(output, cases[i]);
      EXPECT_FALSE(fit.ok()) << to_string(output) << " case " << i;
      EXPECT_FALSE(fit.reason.empty());
      EXPECT_TRUE(std::isnan(fit.scale));
      EXPECT_EQ(fit.anchors_used, 0u);
      EXPECT_THROW(apply_scene_anchor(fit, cv::Mat(2, 2, CV_32FC1, cv::Scalar(1))), Error);
    }
  // Inverse depth rising with depth: no positive scale fits.
  const SceneAnchorFit backwards =
      fit_scene_anchor(MonocularOutput::kInverseDepth, {{1, 2, 1}, {2, 4, 1}});
  EXPECT_FALSE(backwards.ok());
  EXPECT_TRUE(std::isnan(backwards.scale));
}

TEST(SceneAnchor, ApplyGivesNoDepthWhereInverseDepthIsNotPositive) {
  // 1/d = 0.5·x − 0.1 from anchors at x = 1 (2.5 m) and x = 2 (1.111 m).
  const SceneAnchorFit fit =
      fit_scene_anchor(MonocularOutput::kInverseDepth, {{1, 1 / 0.4, 1}, {2, 1 / 0.9, 1}});
  ASSERT_TRUE(fit.ok()) << fit.reason;
  EXPECT_NEAR(fit.scale, 0.5, 1e-9);
  EXPECT_NEAR(fit.shift, -0.1, 1e-9);
  cv::Mat network(1, 5, CV_32FC1);
  network.at<float>(0, 0) = 1;
  network.at<float>(0, 1) = 0.15f;  // 1/d < 0: no depth, not a negative one
  network.at<float>(0, 2) = 0;      // 1/d = −0.1
  network.at<float>(0, 3) = std::nanf("");
  network.at<float>(0, 4) = 4;
  const cv::Mat d = apply_scene_anchor(fit, network);
  EXPECT_NEAR(d.at<float>(0, 0), 2.5, 1e-5);
  EXPECT_EQ(d.at<float>(0, 1), 0.0f);
  EXPECT_EQ(d.at<float>(0, 2), 0.0f);
  EXPECT_EQ(d.at<float>(0, 3), 0.0f);
  EXPECT_NEAR(d.at<float>(0, 4), 1 / 1.9, 1e-5);
  cv::Mat doubles;
  network.convertTo(doubles, CV_64FC1);
  EXPECT_THROW(apply_scene_anchor(fit, doubles), Error);
}

// The band under a body: as wide as its box, half as tall, right below it;
// the body's own mask where the band would leave the frame.
TEST(AnchorRegion, TheBandBelowTheObjectOrItsMaskAtTheFramesEdge) {
  cv::Mat mask(20, 30, CV_8UC1, cv::Scalar(0));
  mask(cv::Rect(10, 4, 6, 8)).setTo(1);
  EXPECT_EQ(cv::countNonZero(anchor_region_pixels(mask, AnchorRegion::kObject) != mask), 0);
  const cv::Mat below = anchor_region_pixels(mask, AnchorRegion::kBelow);
  EXPECT_EQ(cv::boundingRect(below), cv::Rect(10, 12, 6, 4));
  EXPECT_EQ(cv::countNonZero(below), 24);
  cv::Mat low(20, 30, CV_8UC1, cv::Scalar(0));
  low(cv::Rect(3, 14, 4, 6)).setTo(1);  // touches the bottom row
  EXPECT_EQ(cv::countNonZero(anchor_region_pixels(low, AnchorRegion::kBelow) != low), 0);
  EXPECT_EQ(parse_anchor_region("below"), AnchorRegion::kBelow);
  EXPECT_EQ(to_string(AnchorRegion::kObject), "object");
  EXPECT_THROW(parse_anchor_region("above"), Error);
}

}  // namespace
}  // namespace fbd::vision
