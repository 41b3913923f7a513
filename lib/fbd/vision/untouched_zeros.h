#pragma once
// A zeroed image whose memory the kernel maps only where it is written.
// A source-resolution mask holds a few hundred pixels of object in a frame of
// a million: cv::Mat::zeros writes (and so makes the kernel hand out) every
// page of it, which in a fresh process costs more than the mask's own work.
// Reading such an image outside what was written still reads zeros.
#include <opencv2/core.hpp>

namespace fbd::vision {

// Like cv::Mat::zeros(size, type), for images of at least a few pages (a
// smaller one comes from the heap). The memory goes back to the system when
// the last Mat sharing it is released.
cv::Mat untouched_zeros(cv::Size size, int type);

}  // namespace fbd::vision
