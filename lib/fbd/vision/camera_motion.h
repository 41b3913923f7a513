#pragma once
// The camera's own motion over a window of frames: each frame's similarity
// (shift, rotation, zoom: what a shaking hand does over a fraction of a
// second) to a key frame, fitted with RANSAC to the background's corners
// followed by pyramidal Lucas–Kanade; moving objects are the outliers. The
// segmenter stabilises its frames with it (moving_region.h), and the
// contact timing compares positions with it taken out
// (ObjectFrame::to_reference).
#include <opencv2/core.hpp>
#include <vector>

namespace fbd::vision {

// A key frame's corners (spread over every part of the frame) and pyramid,
// against which other frames of the same view are fitted.
class KeyFrameMotion {
 public:
  explicit KeyFrameMotion(const cv::Mat& key_gray);  // CV_8UC1
  // `gray`'s pixels → the key frame's (2×3 CV_64F). Identity when too few
  // corners agree, or the motion is below a tenth of a pixel everywhere (a
  // tripod: resampling would only blur).
  cv::Mat to_key(const cv::Mat& gray, double ransac_px) const;

 private:
  std::vector<cv::Point2f> corners_;
  std::vector<cv::Mat> pyramid_;
};

// Every frame's similarity to gray[key] (frames CV_8UC1 of one size). A
// still camera needs none: when frames spread over the window all fit the
// identity, the ones between them are not fitted (a hand's shake is slow
// next to any frame rate, so it would show in those).
std::vector<cv::Mat> motions_to_key(const std::vector<cv::Mat>& gray, size_t key, double ransac_px);

// Similarities fitted at a working size `work`, in the pixels of the source
// size `src` that was resized to it. Empty when every one is the identity.
std::vector<cv::Matx23d> motions_at_source(const std::vector<cv::Mat>& to_key_work, cv::Size src,
                                           cv::Size work);

// The working size the segmenter and the fit below use: `src` scaled down
// to at most `work_width` wide.
cv::Size working_size(cv::Size src, int work_width);

struct CameraMotionOptions {
  int work_width = 480;    // fitted on frames downscaled to this width
  double ransac_px = 1.0;  // background corners agree with the fit to this (working pixels)
};

// The camera's motion from each frame (BGR, source size) to frames_bgr[key],
// in source pixels; empty when the camera stood still (or the view has too
// few corners to tell).
std::vector<cv::Matx23d> camera_motion_to_key(const std::vector<cv::Mat>& frames_bgr, size_t key,
                                              const CameraMotionOptions& options = {});

}  // namespace fbd::vision
