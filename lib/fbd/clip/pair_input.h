#pragma once
// The correspondence network's view of one frame (the study's RGB-F input):
// the object's crop in RGB and the optical flow from it to the previous
// frame's crop. The builder stores pairs made by this function and inference
// makes its input with it, so training and inference see the same thing.
#include <opencv2/core.hpp>
#include <vector>

#include "fbd/vision/optical_flow.h"

namespace fbd::clip {

struct PairInput {
  cv::Mat rgb;   // CV_8UC3 RGB crop
  cv::Mat flow;  // CV_32FC2, crop pixels, from this frame to the previous one
};

// The window's frames cut to `box` (source pixels) and resized to a square
// of `size` pixels: the crops the store keeps and the network sees.
std::vector<cv::Mat> crop_frames(const std::vector<cv::Mat>& frames_bgr, const cv::Rect& box,
                                 int size);

// `crops_bgr` are a sequence's crops (same box, same size); the first frame
// has itself as its previous one (zero flow). Throws fbd::Error (input) for
// a frame outside the crops.
PairInput make_pair_input(const std::vector<cv::Mat>& crops_bgr, size_t frame,
                          vision::OpticalFlow& flow);

}  // namespace fbd::clip
