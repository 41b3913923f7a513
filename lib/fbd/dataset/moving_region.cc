#include "fbd/dataset/moving_region.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "fbd/core/error.h"

namespace fbd::dataset {
namespace {

cv::Mat median_background(const std::vector<cv::Mat>& gray) {
  const int rows = gray[0].rows, cols = gray[0].cols;
  cv::Mat bg(rows, cols, CV_8UC1);
  std::vector<uint8_t> v(gray.size());
  const size_t mid = v.size() / 2;
  for (int y = 0; y < rows; ++y) {
    for (int x = 0; x < cols; ++x) {
      for (size_t k = 0; k < gray.size(); ++k) v[k] = gray[k].at<uint8_t>(y, x);
      std::nth_element(v.begin(), v.begin() + static_cast<long>(mid), v.end());
      bg.at<uint8_t>(y, x) = v[mid];
    }
  }
  return bg;
}

struct Blob {
  cv::Rect box;
  cv::Point2d centre;
  int label = 0;
  double area = 0;
};

std::vector<Blob> blobs_of(const cv::Mat& fg, cv::Mat* labels, double min_area) {
  cv::Mat stats, centroids;
  const int n = cv::connectedComponentsWithStats(fg, *labels, stats, centroids, 8, CV_32S);
  std::vector<Blob> out;
  for (int i = 1; i < n; ++i) {
    const double area = stats.at<int>(i, cv::CC_STAT_AREA);
    if (area < min_area) continue;
    Blob b;
    b.box = cv::Rect(stats.at<int>(i, cv::CC_STAT_LEFT), stats.at<int>(i, cv::CC_STAT_TOP),
                     stats.at<int>(i, cv::CC_STAT_WIDTH), stats.at<int>(i, cv::CC_STAT_HEIGHT));
    b.centre = {centroids.at<double>(i, 0), centroids.at<double>(i, 1)};
    b.label = i;
    b.area = area;
    out.push_back(b);
  }
  return out;
}

}  // namespace

MovingRegion segment_moving_region(const std::vector<cv::Mat>& frames, size_t key_frame,
                                   const MovingRegionOptions& o) {
  MovingRegion out;
  const size_t n = frames.size();
  out.masks.assign(n, cv::Mat());
  out.boxes.assign(n, cv::Rect());
  if (n < 3 || key_frame >= n) return out;
  const cv::Size src = frames[0].size();
  const double scale = std::min(1.0, static_cast<double>(o.work_width) / src.width);
  const cv::Size work(std::max(1, static_cast<int>(std::lround(src.width * scale))),
                      std::max(1, static_cast<int>(std::lround(src.height * scale))));
  std::vector<cv::Mat> gray(n);
  for (size_t k = 0; k < n; ++k) {
    cv::Mat g, small;
    cv::cvtColor(frames[k], g, cv::COLOR_BGR2GRAY);
    cv::resize(g, small, work, 0, 0, cv::INTER_AREA);
    cv::GaussianBlur(small, gray[k], {3, 3}, 0.8);
  }
  const cv::Mat bg = median_background(gray);
  const double min_area = std::max(3.0, o.min_area_fraction * work.area());
  const cv::Mat kernel =
      cv::getStructuringElement(cv::MORPH_ELLIPSE, {2 * o.close_px + 1, 2 * o.close_px + 1});

  // Foreground and blobs of every frame.
  std::vector<cv::Mat> labels(n);
  std::vector<std::vector<Blob>> blobs(n);
  for (size_t k = 0; k < n; ++k) {
    cv::Mat diff;
    cv::absdiff(gray[k], bg, diff);
    // Noise level from the median absolute difference: most pixels are background.
    cv::Mat flat = diff.reshape(1, 1).clone();
    std::nth_element(flat.begin<uint8_t>(), flat.begin<uint8_t>() + flat.cols / 2, flat.end<uint8_t>());
    const double sigma = 1.4826 * flat.at<uint8_t>(0, flat.cols / 2);
    const double thr = std::max(o.min_threshold, o.noise_sigmas * sigma);
    cv::Mat fg = diff > thr;
    cv::morphologyEx(fg, fg, cv::MORPH_CLOSE, kernel);
    blobs[k] = blobs_of(fg, &labels[k], min_area);
  }

  // The object at the collision: the blob whose pixels change most between the
  // neighbouring frames (a colliding object moves fast just before contact).
  const size_t kp = key_frame > 0 ? key_frame - 1 : key_frame + 1;
  const size_t kn = key_frame + 1 < n ? key_frame + 1 : key_frame - 1;
  cv::Mat motion;
  cv::absdiff(gray[kp], gray[kn], motion);
  int best = -1;
  double best_score = 0;
  for (size_t b = 0; b < blobs[key_frame].size(); ++b) {
    const Blob& blob = blobs[key_frame][b];
    const cv::Mat inside = labels[key_frame](blob.box) == blob.label;
    const double score = cv::sum(motion(blob.box) & inside)[0] / 255.0 + blob.area;
    if (score > best_score) best_score = score, best = static_cast<int>(b);
  }
  if (best < 0) return out;

  auto keep = [&](size_t k, const Blob& b) {
    cv::Mat m = labels[k] == b.label;
    cv::Mat full;
    cv::resize(m, full, src, 0, 0, cv::INTER_NEAREST);
    out.masks[k] = full;
    out.boxes[k] = cv::boundingRect(full);
    out.union_box = out.found_frames == 0 ? out.boxes[k] : (out.union_box | out.boxes[k]);
    ++out.found_frames;
  };
  keep(key_frame, blobs[key_frame][static_cast<size_t>(best)]);
  // Follow the blob forwards and backwards: the nearest blob of similar size.
  for (int dir : {1, -1}) {
    Blob prev = blobs[key_frame][static_cast<size_t>(best)];
    for (int k = static_cast<int>(key_frame) + dir; k >= 0 && k < static_cast<int>(n); k += dir) {
      const double reach = 1.5 * std::max(prev.box.width, prev.box.height) + 4;
      const Blob* next = nullptr;
      double best_d = reach;
      for (const Blob& b : blobs[static_cast<size_t>(k)]) {
        const double d = cv::norm(b.centre - prev.centre);
        const double size_ratio = b.area / prev.area;
        if (d < best_d && size_ratio > 0.25 && size_ratio < 4.0) best_d = d, next = &b;
      }
      if (!next) break;  // lost: leave the rest empty rather than guess
      keep(static_cast<size_t>(k), *next);
      prev = *next;
    }
  }
  return out;
}

double mask_iou(const cv::Mat& a, const cv::Mat& b) {
  if (a.empty() && b.empty()) return 1.0;
  if (a.empty() || b.empty()) {
    const cv::Mat& m = a.empty() ? b : a;
    return cv::countNonZero(m) == 0 ? 1.0 : 0.0;
  }
  if (a.size() != b.size()) throw_internal_error("mask_iou", "masks differ in size");
  const int inter = cv::countNonZero((a != 0) & (b != 0));
  const int uni = cv::countNonZero((a != 0) | (b != 0));
  return uni == 0 ? 1.0 : static_cast<double>(inter) / uni;
}

}  // namespace fbd::dataset
