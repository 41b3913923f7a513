#pragma once
// The standard monocular depth-map metrics (Eigen et al. 2014, as Monodepth2
// evaluates them), so the monocular baselines and the impact-anchored scene
// depth are scored the way the depth literature scores them.
#include <opencv2/core.hpp>

#include <cstddef>

namespace fbd::vision {

struct DepthMapMetricOptions {
  // Predictions are clamped to [min_depth_m, max_depth_m] before scoring (the
  // usual evaluation range), so a far outlier counts as the range's end.
  bool clamp_predictions = true;
  double min_depth_m = 0.1;
  double max_depth_m = 100;
  // Scale each prediction by median(truth / predicted) first: only for
  // relative-depth models; a metric model is scored as it is.
  bool median_scaling = false;
};

// Over the valid pixels: truth finite and > 0, prediction finite and > 0
// (0 is "no depth", e.g. where an anchored inverse depth is not positive, so
// it is left out rather than clamped up), inside the mask when one is given.
struct DepthMapMetrics {
  double abs_rel = 0;   // mean |p − t| / t
  double sq_rel = 0;    // mean (p − t)² / t (in m: the literature's name is kept)
  double rmse_m = 0;    // sqrt(mean (p − t)²)
  double rmse_log = 0;  // sqrt(mean (ln p − ln t)²)
  // Share of pixels with max(p / t, t / p) < 1.25, 1.25², 1.25³.
  double delta1 = 0, delta2 = 0, delta3 = 0;
  size_t pixels = 0;        // valid pixels scored
  size_t truth_pixels = 0;  // pixels with a truth depth (in the mask): pixels / truth_pixels
                            // is the prediction's coverage
  size_t images = 0;        // maps averaged: 1 for one map with a valid pixel, else 0
};

// Scores one map. `predicted_m` and `truth_m` are CV_32FC1 of one size (truth 0
// = no measurement); `mask` is empty (all pixels) or CV_8UC1 of that size
// (nonzero = scored, e.g. static pixels only). Metrics are NaN when no pixel
// is valid. Throws fbd::Error naming the map and what differs on a type or
// size mismatch, or on a bad clamp range.
DepthMapMetrics depth_map_metrics(const cv::Mat& predicted_m, const cv::Mat& truth_m,
                                  const cv::Mat& mask = {},
                                  const DepthMapMetricOptions& options = {});

// Metrics over a set of maps: each map's metrics averaged over the maps with
// a valid pixel (the usual convention, so a large map does not outweigh the
// others), with the total pixel counts.
class DepthMapMetricSums {
 public:
  explicit DepthMapMetricSums(const DepthMapMetricOptions& options = {}) : options_(options) {}

  // Scores one map (as depth_map_metrics) and adds it; returns its metrics.
  DepthMapMetrics add(const cv::Mat& predicted_m, const cv::Mat& truth_m, const cv::Mat& mask = {});
  // Adds a map scored elsewhere; one without a valid pixel adds only its
  // truth pixels.
  void add(const DepthMapMetrics& image);

  // Per-map averages; `images` and the pixel counts are totals. NaN metrics
  // when no map had a valid pixel.
  DepthMapMetrics mean() const;

 private:
  DepthMapMetricOptions options_;
  DepthMapMetrics sum_;  // sums of the per-map metrics, totals of the counts
};

// median(truth / predicted) over the valid pixels (no clamping): the scale of
// the "LiDAR-median-aligned" oracle. NaN when no pixel is valid. Same input
// checks as depth_map_metrics.
double median_ratio_scale(const cv::Mat& predicted_m, const cv::Mat& truth_m,
                          const cv::Mat& mask = {});

// Median of the finite positive values of a CV_32FC1 map inside `mask` (empty
// = all pixels, else CV_8UC1 of the map's size): the network's value at the
// colliding object. NaN when there is none.
double median_in_mask(const cv::Mat& map, const cv::Mat& mask);

}  // namespace fbd::vision
