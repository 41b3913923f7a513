#include "fbd/vision/depth_map_metrics.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "fbd/core/error.h"
#include "fbd/core/math_constants.h"
#include "fbd/core/stats.h"

namespace fbd::vision {

namespace {

std::string size_text(const cv::Mat& m) {
  return std::to_string(m.cols) + "x" + std::to_string(m.rows);
}

void check_depth_map(const cv::Mat& map, const std::string& what, const std::string& name) {
  if (map.empty()) throw_input_error(what, name + " map is empty", name);
  if (map.type() != CV_32FC1)
    throw_input_error(what, name + " map is " + cv::typeToString(map.type()) + ", not CV_32FC1",
                      name);
}

void check_mask(const cv::Mat& mask, cv::Size size, const std::string& what) {
  if (mask.empty()) return;
  if (mask.type() != CV_8UC1)
    throw_input_error(what, "mask is " + cv::typeToString(mask.type()) + ", not CV_8UC1", "mask");
  if (mask.size() != size)
    throw_input_error(what,
                      "mask is " + size_text(mask) + " but the maps are " +
                          std::to_string(size.width) + "x" + std::to_string(size.height),
                      "mask");
}

void check_pair(const cv::Mat& predicted, const cv::Mat& truth, const cv::Mat& mask,
                const std::string& what) {
  check_depth_map(predicted, what, "predicted");
  check_depth_map(truth, what, "truth");
  if (predicted.size() != truth.size())
    throw_input_error(
        what, "predicted map is " + size_text(predicted) + " but truth map is " + size_text(truth),
        "size");
  check_mask(mask, truth.size(), what);
}

bool valid_depth(float v) {
  return std::isfinite(v) && v > 0;
}

// Calls f(predicted, truth) for each valid pixel, in row order; returns the
// number of pixels with a truth depth inside the mask.
template <typename F>
size_t for_valid(const cv::Mat& predicted, const cv::Mat& truth, const cv::Mat& mask, F&& f) {
  size_t truth_pixels = 0;
  for (int r = 0; r < truth.rows; ++r) {
    const float* p = predicted.ptr<float>(r);
    const float* t = truth.ptr<float>(r);
    const uchar* m = mask.empty() ? nullptr : mask.ptr<uchar>(r);
    for (int c = 0; c < truth.cols; ++c) {
      if ((m && !m[c]) || !valid_depth(t[c])) continue;
      ++truth_pixels;
      if (valid_depth(p[c])) f(static_cast<double>(p[c]), static_cast<double>(t[c]));
    }
  }
  return truth_pixels;
}

DepthMapMetrics nan_metrics() {
  DepthMapMetrics m;
  m.abs_rel = m.sq_rel = m.rmse_m = m.rmse_log = kNaN;
  m.delta1 = m.delta2 = m.delta3 = kNaN;
  return m;
}

}  // namespace

DepthMapMetrics depth_map_metrics(const cv::Mat& predicted_m, const cv::Mat& truth_m,
                                  const cv::Mat& mask, const DepthMapMetricOptions& options) {
  const std::string what = "depth map metrics";
  check_pair(predicted_m, truth_m, mask, what);
  if (options.clamp_predictions &&
      !(options.min_depth_m > 0 && options.max_depth_m > options.min_depth_m))
    throw_input_error(what,
                      "clamp range [" + std::to_string(options.min_depth_m) + ", " +
                          std::to_string(options.max_depth_m) + "] m is not 0 < min < max",
                      "min_depth_m");

  double scale = 1;
  if (options.median_scaling) scale = median_ratio_scale(predicted_m, truth_m, mask);

  double abs_rel = 0, sq_rel = 0, sq = 0, sq_log = 0;
  size_t n = 0, d1 = 0, d2 = 0, d3 = 0;
  const size_t truth_pixels = for_valid(predicted_m, truth_m, mask, [&](double p, double t) {
    p *= scale;
    if (options.clamp_predictions) p = std::clamp(p, options.min_depth_m, options.max_depth_m);
    const double e = p - t;
    abs_rel += std::abs(e) / t;
    sq_rel += e * e / t;
    sq += e * e;
    const double el = std::log(p) - std::log(t);
    sq_log += el * el;
    const double ratio = std::max(p / t, t / p);
    d1 += ratio < 1.25;
    d2 += ratio < 1.25 * 1.25;
    d3 += ratio < 1.25 * 1.25 * 1.25;
    ++n;
  });

  DepthMapMetrics m = nan_metrics();
  m.truth_pixels = truth_pixels;
  if (n == 0) return m;
  const double k = static_cast<double>(n);
  m.abs_rel = abs_rel / k;
  m.sq_rel = sq_rel / k;
  m.rmse_m = std::sqrt(sq / k);
  m.rmse_log = std::sqrt(sq_log / k);
  m.delta1 = static_cast<double>(d1) / k;
  m.delta2 = static_cast<double>(d2) / k;
  m.delta3 = static_cast<double>(d3) / k;
  m.pixels = n;
  m.images = 1;
  return m;
}

DepthMapMetrics DepthMapMetricSums::add(const cv::Mat& predicted_m, const cv::Mat& truth_m,
                                        const cv::Mat& mask) {
  const DepthMapMetrics m = depth_map_metrics(predicted_m, truth_m, mask, options_);
  add(m);
  return m;
}

void DepthMapMetricSums::add(const DepthMapMetrics& image) {
  sum_.truth_pixels += image.truth_pixels;
  if (image.images == 0 || image.pixels == 0) return;
  // A mean of several maps added back weighs as the maps it averages.
  const double w = static_cast<double>(image.images);
  sum_.abs_rel += w * image.abs_rel;
  sum_.sq_rel += w * image.sq_rel;
  sum_.rmse_m += w * image.rmse_m;
  sum_.rmse_log += w * image.rmse_log;
  sum_.delta1 += w * image.delta1;
  sum_.delta2 += w * image.delta2;
  sum_.delta3 += w * image.delta3;
  sum_.pixels += image.pixels;
  sum_.images += image.images;
}

DepthMapMetrics DepthMapMetricSums::mean() const {
  DepthMapMetrics m = nan_metrics();
  m.pixels = sum_.pixels;
  m.truth_pixels = sum_.truth_pixels;
  m.images = sum_.images;
  if (sum_.images == 0) return m;
  const double k = static_cast<double>(sum_.images);
  m.abs_rel = sum_.abs_rel / k;
  m.sq_rel = sum_.sq_rel / k;
  m.rmse_m = sum_.rmse_m / k;
  m.rmse_log = sum_.rmse_log / k;
  m.delta1 = sum_.delta1 / k;
  m.delta2 = sum_.delta2 / k;
  m.delta3 = sum_.delta3 / k;
  return m;
}

double median_ratio_scale(const cv::Mat& predicted_m, const cv::Mat& truth_m, const cv::Mat& mask) {
  check_pair(predicted_m, truth_m, mask, "median ratio scale");
  std::vector<double> ratios;
  for_valid(predicted_m, truth_m, mask, [&](double p, double t) { ratios.push_back(t / p); });
  return ratios.empty() ? kNaN : median(std::move(ratios));
}

double median_in_mask(const cv::Mat& map, const cv::Mat& mask) {
  const std::string what = "median in mask";
  check_depth_map(map, what, "network");
  check_mask(mask, map.size(), what);
  std::vector<double> values;
  for (int r = 0; r < map.rows; ++r) {
    const float* v = map.ptr<float>(r);
    const uchar* m = mask.empty() ? nullptr : mask.ptr<uchar>(r);
    for (int c = 0; c < map.cols; ++c)
      if ((!m || m[c]) && valid_depth(v[c])) values.push_back(v[c]);
  }
  return values.empty() ? kNaN : median(std::move(values));
}

}  // namespace fbd::vision
