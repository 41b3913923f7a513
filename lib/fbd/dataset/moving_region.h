#pragma once
// Masks of the moving object around a collision, made without any labels:
// a per-pixel median background over the sequence (the camera is on a
// tripod or held still for a fraction of a second), the difference of each
// frame to it, and a connected component followed from frame to frame
// starting at the frame of the collision.
#include <opencv2/core.hpp>
#include <vector>

namespace fbd::dataset {

struct MovingRegionOptions {
  int work_width = 480;           // segmentation runs on frames downscaled to this width
  double noise_sigmas = 5.0;      // foreground: difference above this many noise σ
  double min_threshold = 10.0;    // and above this many 8-bit levels
  double min_area_fraction = 2e-5;  // of the working frame; smaller blobs are noise
  int close_px = 2;               // morphological closing radius (working pixels)
};

struct MovingRegion {
  std::vector<cv::Mat> masks;  // CV_8UC1, 255 on the object, source resolution; empty Mat when not found
  std::vector<cv::Rect> boxes; // source-resolution boxes (empty when not found)
  cv::Rect union_box;          // of all found boxes
  int found_frames = 0;
};

// `key_frame` is the frame nearest the collision (from the sound onset).
MovingRegion segment_moving_region(const std::vector<cv::Mat>& frames_bgr, size_t key_frame,
                                   const MovingRegionOptions& options = {});

// Intersection over union of two binary masks (non-zero = set); 1 when both are empty.
double mask_iou(const cv::Mat& a, const cv::Mat& b);

}  // namespace fbd::dataset
