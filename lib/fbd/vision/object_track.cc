#include "fbd/vision/object_track.h"

#include <opencv2/imgproc.hpp>
#include <opencv2/tracking.hpp>

#include "fbd/core/error.h"
#include "fbd/core/parallel.h"

namespace fbd::vision {

cv::Mat object_mask(const ObjectFrame& f) {
  if (!f.mask.empty()) return f.mask;
  if (f.bbox.empty() || f.bgr.empty()) return {};
  cv::Mat mask = cv::Mat::zeros(f.bgr.size(), CV_8UC1);
  const cv::Point center(f.bbox.x + f.bbox.width / 2, f.bbox.y + f.bbox.height / 2);
  cv::ellipse(mask, center, cv::Size(f.bbox.width / 2, f.bbox.height / 2), 0, 0, 360, 255,
              cv::FILLED);
  return mask;
}

namespace {

// The part of the mask that holds every set pixel.
cv::Rect scan_box(const cv::Mat& mask, const cv::Rect& bound) {
  const cv::Rect whole(0, 0, mask.cols, mask.rows);
  return bound.empty() ? whole : bound & whole;
}

cv::Rect mask_scan_box(const ObjectFrame& f) {
  return scan_box(f.mask, f.mask_bound);
}

}  // namespace

bool mask_centroid(const cv::Mat& mask, const cv::Rect& bound, cv::Point2d* centroid) {
  if (mask.empty()) return false;
  const cv::Rect scan = scan_box(mask, bound);
  const cv::Moments m = cv::moments(mask(scan), true);
  if (!(m.m00 > 0)) return false;
  *centroid = {scan.x + m.m10 / m.m00, scan.y + m.m01 / m.m00};
  return true;
}

cv::Rect object_bbox(const ObjectFrame& f) {
  if (f.mask.empty()) return f.bbox;
  const cv::Rect scan = mask_scan_box(f);
  const cv::Rect b = cv::boundingRect(f.mask(scan));
  return b.empty() ? cv::Rect() : b + scan.tl();
}

bool object_in_view(const ObjectFrame& f, int min_pixels) {
  const cv::Size size = f.mask.empty() ? f.bgr.size() : f.mask.size();
  const cv::Rect box = object_bbox(f);
  if (box.empty() || size.empty()) return false;
  if (box.x <= 0 || box.y <= 0 || box.br().x >= size.width || box.br().y >= size.height)
    return false;
  if (!f.mask.empty()) return cv::countNonZero(f.mask(mask_scan_box(f))) >= min_pixels;
  return box.area() >= min_pixels;
}

cv::Point2d object_centroid(const ObjectFrame& f) {
  if (f.has_position()) return f.position;
  if (!f.mask.empty()) {
    cv::Point2d c;
    return mask_centroid(f.mask, f.mask_bound, &c) ? c : cv::Point2d(0, 0);
  }
  return {f.bbox.x + 0.5 * f.bbox.width, f.bbox.y + 0.5 * f.bbox.height};
}

namespace {

// CSRT's defaults search 33 scales with a 200 px template. The masks take
// only the box's place from it (their pixels come from the foreground): 9
// scales on a 100 px template cost a fraction and, on the 72 clips of
// docs/results.md, keep the mask IoU and all but a few detections.
cv::TrackerCSRT::Params csrt_params() {
  cv::TrackerCSRT::Params p;
  p.template_size = 100;
  p.number_of_scales = 9;
  return p;
}

}  // namespace

std::vector<cv::Rect> track_object(const std::vector<cv::Mat>& frames_bgr, size_t start,
                                   cv::Rect initial_bbox) {
  if (start >= frames_bgr.size()) throw_input_error("track_object", "start frame out of range");
  const cv::Rect frame_rect(0, 0, frames_bgr[start].cols, frames_bgr[start].rows);
  if (initial_bbox.empty() || (initial_bbox & frame_rect) != initial_bbox)
    throw_input_error("track_object", "initial box is empty or outside the frame");
  std::vector<cv::Rect> boxes(frames_bgr.size());
  boxes[start] = initial_bbox;
  // One pass each way from the start frame; a lost object stays lost. The
  // two passes share nothing, so they run side by side.
  parallel_items(2, [&](int64_t pass) {
    const int dir = pass == 0 ? +1 : -1;
    auto tracker = cv::TrackerCSRT::create(csrt_params());
    tracker->init(frames_bgr[start], initial_bbox);
    for (int i = static_cast<int>(start) + dir; i >= 0 && i < static_cast<int>(frames_bgr.size());
         i += dir) {
      cv::Rect box;
      if (!tracker->update(frames_bgr[i], box)) break;
      box &= frame_rect;
      if (box.empty()) break;
      boxes[static_cast<size_t>(i)] = box;
    }
  });
  return boxes;
}

}  // namespace fbd::vision
