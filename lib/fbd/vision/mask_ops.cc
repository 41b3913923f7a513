#include "fbd/vision/mask_ops.h"

#include <cmath>
#include <opencv2/imgproc.hpp>

namespace fbd::vision {

void fill_holes(cv::Mat& mask) {
  cv::Mat padded;
  cv::copyMakeBorder(mask, padded, 1, 1, 1, 1, cv::BORDER_CONSTANT, 0);
  cv::floodFill(padded, cv::Point(0, 0), 255);
  cv::Mat holes = padded(cv::Rect(1, 1, mask.cols, mask.rows)) == 0;
  mask |= holes;
}

cv::Rect grown(const cv::Rect& r, double fraction, int px, const cv::Size& frame) {
  const int dx = static_cast<int>(std::ceil(fraction * r.width)) + px;
  const int dy = static_cast<int>(std::ceil(fraction * r.height)) + px;
  return cv::Rect(r.x - dx, r.y - dy, r.width + 2 * dx, r.height + 2 * dy) &
         cv::Rect({0, 0}, frame);
}

}  // namespace fbd::vision
