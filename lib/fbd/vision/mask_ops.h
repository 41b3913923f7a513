#pragma once
// Small operations on binary masks and boxes that several stages share.
#include <opencv2/core.hpp>

namespace fbd::vision {

// Fills the enclosed holes of a binary mask (CV_8UC1, 255 set): an object
// whose inside matches the background is still one solid object.
void fill_holes(cv::Mat& mask);

// `r` grown on every side by `fraction` of its size plus `px`, clipped to `frame`.
cv::Rect grown(const cv::Rect& r, double fraction, int px, const cv::Size& frame);

}  // namespace fbd::vision
