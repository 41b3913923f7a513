// Depth-map metrics against values worked out by hand, and the median-ratio
// alignment of the LiDAR-aligned oracle.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "fbd/core/error.h"
#include "fbd/vision/depth_map_metrics.h"

namespace fbd::vision {
namespace {

cv::Mat map_of(int rows, int cols, std::initializer_list<float> values) {
  cv::Mat m(rows, cols, CV_32FC1);
  auto it = values.begin();
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) m.at<float>(r, c) = *it++;
  return m;
}

// A 6x4 truth with depths from 1 to 24 m.
cv::Mat ramp_truth() {
  cv::Mat t(4, 6, CV_32FC1);
  for (int r = 0; r < t.rows; ++r)
    for (int c = 0; c < t.cols; ++c) t.at<float>(r, c) = 1.0f + r * 6 + c;
  return t;
}

TEST(DepthMapMetrics, TinyMapByHand) {
  // Pixel (0,2) has no truth; pixel (1,2) is masked out. The four scored pixels are
  // p/t = 1.1/1, 1.5/2, 4/4, 8/5: errors 0.1, −0.5, 0, 3.
  const cv::Mat truth = map_of(2, 3, {1, 2, 0, 4, 5, 10});
  const cv::Mat predicted = map_of(2, 3, {1.1f, 1.5f, 3, 4, 8, 90});
  cv::Mat mask(2, 3, CV_8UC1, cv::Scalar(255));
  mask.at<uchar>(1, 2) = 0;
  const DepthMapMetrics m = depth_map_metrics(predicted, truth, mask);
  EXPECT_EQ(m.pixels, 4u);
  EXPECT_EQ(m.truth_pixels, 4u);
  EXPECT_EQ(m.images, 1u);
  EXPECT_NEAR(m.abs_rel, (0.1 / 1 + 0.5 / 2 + 0 + 3.0 / 5) / 4, 1e-6);
  EXPECT_NEAR(m.sq_rel, (0.01 / 1 + 0.25 / 2 + 0 + 9.0 / 5) / 4, 1e-6);
  EXPECT_NEAR(m.rmse_m, std::sqrt((0.01 + 0.25 + 0 + 9) / 4), 1e-6);
  const double l1 = std::log(1.1), l2 = std::log(0.75), l4 = std::log(1.6);
  EXPECT_NEAR(m.rmse_log, std::sqrt((l1 * l1 + l2 * l2 + l4 * l4) / 4), 1e-6);
  // Ratios 1.1, 1.333, 1, 1.6 against 1.25, 1.5625, 1.953.
  EXPECT_DOUBLE_EQ(m.delta1, 0.5);
  EXPECT_DOUBLE_EQ(m.delta2, 0.75);
  EXPECT_DOUBLE_EQ(m.delta3, 1.0);

  // Without the mask the sixth pixel (9x too far) counts as well.
  const DepthMapMetrics all = depth_map_metrics(predicted, truth);
  EXPECT_EQ(all.pixels, 5u);
  EXPECT_NEAR(all.abs_rel, (0.1 / 1 + 0.5 / 2 + 0 + 3.0 / 5 + 80.0 / 10) / 5, 1e-6);
  EXPECT_DOUBLE_EQ(all.delta3, 0.8);
}

TEST(DepthMapMetrics, PerfectAndUniformlyTooFar) {
  const cv::Mat truth = ramp_truth();
  const DepthMapMetrics perfect = depth_map_metrics(truth, truth);
  EXPECT_EQ(perfect.pixels, 24u);
  EXPECT_NEAR(perfect.abs_rel, 0, 1e-12);
  EXPECT_NEAR(perfect.rmse_m, 0, 1e-12);
  EXPECT_NEAR(perfect.rmse_log, 0, 1e-12);
  EXPECT_DOUBLE_EQ(perfect.delta1, 1.0);

  const cv::Mat far = truth * 1.3;
  const DepthMapMetrics m = depth_map_metrics(far, truth);
  EXPECT_DOUBLE_EQ(m.delta1, 0.0);  // 1.3 ≥ 1.25
  EXPECT_DOUBLE_EQ(m.delta2, 1.0);  // 1.3 < 1.5625
  EXPECT_NEAR(m.abs_rel, 0.3, 1e-6);
  EXPECT_NEAR(m.rmse_log, std::log(1.3), 1e-6);
}

TEST(DepthMapMetrics, ClampsPredictionsAndSkipsMissingOnes) {
  const cv::Mat truth = map_of(1, 4, {100, 0.1f, 5, 5});
  // 250 m clamps to 100 m, 0.01 m to 0.1 m; 0 and NaN are no prediction.
  const cv::Mat predicted = map_of(1, 4, {250, 0.01f, 0, std::nanf("")});
  const DepthMapMetrics m = depth_map_metrics(predicted, truth);
  EXPECT_EQ(m.pixels, 2u);
  EXPECT_EQ(m.truth_pixels, 4u);
  EXPECT_NEAR(m.abs_rel, 0, 1e-6);
  DepthMapMetricOptions raw;
  raw.clamp_predictions = false;
  EXPECT_NEAR(depth_map_metrics(predicted, truth, {}, raw).abs_rel, (1.5 + 0.9) / 2, 1e-5);
}

TEST(DepthMapMetrics, MedianScalingOnlyWhenAsked) {
  const cv::Mat truth = ramp_truth();
  const cv::Mat relative = truth * 0.25;
  EXPECT_NEAR(depth_map_metrics(relative, truth).abs_rel, 0.75, 1e-6);
  DepthMapMetricOptions o;
  o.median_scaling = true;
  EXPECT_NEAR(depth_map_metrics(relative, truth, {}, o).abs_rel, 0, 1e-6);
}

TEST(DepthMapMetrics, MismatchesThrowNamingWhatDiffers) {
  const cv::Mat truth = ramp_truth();
  const cv::Mat small(3, 6, CV_32FC1, cv::Scalar(1));
  try {
    depth_map_metrics(small, truth);
    FAIL() << "size mismatch accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("6x3"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("6x4"), std::string::npos) << e.what();
  }
  cv::Mat doubles;
  truth.convertTo(doubles, CV_64FC1);
  try {
    depth_map_metrics(doubles, truth);
    FAIL() << "CV_64F accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("predicted"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("CV_64F"), std::string::npos) << e.what();
  }
  EXPECT_THROW(depth_map_metrics(truth, truth, cv::Mat(4, 6, CV_32FC1)), Error);
  EXPECT_THROW(depth_map_metrics(truth, truth, cv::Mat(3, 6, CV_8UC1)), Error);
  EXPECT_THROW(median_ratio_scale(small, truth), Error);
  DepthMapMetricOptions bad;
  bad.min_depth_m = 0;
  EXPECT_THROW(depth_map_metrics(truth, truth, {}, bad), Error);
}

TEST(DepthMapMetrics, NoValidPixelGivesNaN) {
  const cv::Mat truth(2, 2, CV_32FC1, cv::Scalar(0));
  const DepthMapMetrics m = depth_map_metrics(truth, truth);
  EXPECT_EQ(m.pixels, 0u);
  EXPECT_EQ(m.images, 0u);
  EXPECT_TRUE(std::isnan(m.abs_rel));
  EXPECT_TRUE(std::isnan(m.delta1));
  EXPECT_TRUE(std::isnan(median_ratio_scale(truth, truth)));
}

TEST(DepthMapMetrics, SumsAverageOverImagesNotPixels) {
  // One pixel 50 % off, then three perfect pixels: per image 0.5 and 0, so the mean is 0.25
  // where a pooled mean over pixels would give 0.125.
  DepthMapMetricSums sums;
  const DepthMapMetrics a = sums.add(map_of(1, 1, {3}), map_of(1, 1, {2}));
  EXPECT_NEAR(a.abs_rel, 0.5, 1e-6);
  sums.add(map_of(1, 3, {1, 2, 3}), map_of(1, 3, {1, 2, 3}));
  // A map with truth but no prediction adds to the coverage count only.
  sums.add(map_of(1, 2, {0, 0}), map_of(1, 2, {4, 4}));
  const DepthMapMetrics m = sums.mean();
  EXPECT_EQ(m.images, 2u);
  EXPECT_EQ(m.pixels, 4u);
  EXPECT_EQ(m.truth_pixels, 6u);
  EXPECT_NEAR(m.abs_rel, 0.25, 1e-6);
  EXPECT_NEAR(m.delta1, 0.5, 1e-12);  // 0 for the first map, 1 for the second

  // A mean added back weighs as the maps it averages.
  DepthMapMetricSums more;
  more.add(m);
  more.add(map_of(1, 1, {1}), map_of(1, 1, {1}));
  EXPECT_EQ(more.mean().images, 3u);
  EXPECT_NEAR(more.mean().abs_rel, 0.5 / 3, 1e-6);
  EXPECT_TRUE(std::isnan(DepthMapMetricSums().mean().abs_rel));
}

TEST(DepthMapMetrics, MedianRatioRecoversScale) {
  const cv::Mat truth = ramp_truth();
  cv::Mat predicted = truth / 3.0;
  // A few wild pixels and a masked-out block do not move the median.
  predicted.at<float>(0, 0) = 1000;
  predicted.at<float>(1, 1) = 0.001f;
  predicted.at<float>(2, 2) = 0;  // no prediction
  cv::Mat mask(truth.size(), CV_8UC1, cv::Scalar(255));
  mask(cv::Rect(3, 0, 3, 4)).setTo(0);
  predicted(cv::Rect(3, 0, 3, 4)).setTo(50);
  EXPECT_NEAR(median_ratio_scale(predicted, truth, mask), 3.0, 1e-5);
  // Without the mask the twelve masked pixels (ratio ≤ 0.48) pull it down.
  EXPECT_LT(median_ratio_scale(predicted, truth), 3.0 - 1e-3);
}

TEST(DepthMapMetrics, MedianInMask) {
  const cv::Mat map = map_of(2, 4, {1, 2, 3, std::nanf(""), 0, -1, 40, 50});
  cv::Mat mask(2, 4, CV_8UC1, cv::Scalar(0));
  mask(cv::Rect(0, 0, 4, 1)).setTo(1);
  mask.at<uchar>(1, 0) = mask.at<uchar>(1, 1) = 1;
  EXPECT_DOUBLE_EQ(median_in_mask(map, mask), 2.0);  // of 1, 2, 3
  EXPECT_DOUBLE_EQ(median_in_mask(map, {}), 3.0);    // of 1, 2, 3, 40, 50
  mask.setTo(0);
  mask.at<uchar>(1, 0) = 1;  // only the 0
  EXPECT_TRUE(std::isnan(median_in_mask(map, mask)));
}

}  // namespace
}  // namespace fbd::vision
