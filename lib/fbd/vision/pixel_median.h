#pragma once
// Medians of 8-bit images, as the segmentation takes them thousands of times
// a window: each the value of rank count/2 (the upper middle of an even
// count), exactly what std::nth_element at count/2 gives.
#include <opencv2/core.hpp>
#include <vector>

namespace fbd::vision {

// Per pixel, the median over `gray` (CV_8UC1 frames of one size).
cv::Mat median_of_frames(const std::vector<cv::Mat>& gray);

// The median of a one-channel image's values (8-bit by its histogram; other
// depths through float).
double median_value(const cv::Mat& m);

}  // namespace fbd::vision
