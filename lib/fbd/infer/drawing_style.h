#pragma once
// What the measuring command's pictures share: the overlay video and the
// timeline plot write their labels in one font and one white.
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

namespace fbd::infer {

inline const cv::Scalar kWhite{255, 255, 255};
inline constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;

}  // namespace fbd::infer
