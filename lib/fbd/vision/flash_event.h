#pragma once
// Flash events (lightning, fireworks, a muzzle flash): a step up in the mean
// luminance of the whole frame or of one cell of a coarse grid, far above
// that series' own frame-to-frame noise, that falls back again. The grid
// lets a flash that lights only part of the frame (a distant firework)
// count. Frames are reduced to a few cell means as they arrive, so a long
// clip is never held in memory. No time is made up: with no flash the
// result carries its reason.
#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace fbd::vision {

struct FlashOptions {
  int grid_cols = 8, grid_rows = 6;
  int luma_width_px = 160;  // frames are downscaled to this width first
  // A step counts when it exceeds this many robust sigmas (1.4826 × MAD of
  // the series' frame-to-frame differences) ...
  double min_step_sigmas = 12;
  // ... and this many 8-bit levels: steps of a level or two are what an
  // encoder's key frames and auto exposure make in a still scene.
  double min_step_levels = 3;
  // A flash falls back below half its step within this time; a step that
  // stays up is a light switched on or a changed scene.
  double max_flash_s = 3.0;
  // Bright frames (and flickers: lightning's return strokes) within this
  // time of a flash's onset belong to it.
  double min_separation_s = 1.0;
};

struct Flash {
  double t_flash_s = 0;      // midpoint of the last dark and the first bright frame's times
  double uncertainty_s = 0;  // (t_first_bright − t_last_dark) / √12: anywhere between
  double t_last_dark_s = 0, t_first_bright_s = 0;
  cv::Rect box;            // the cells that stepped up, in source pixels
  double step_levels = 0;  // the largest cell's step (8-bit levels)
  double snr = 0;          // that step over its series' robust frame-to-frame sigma
};

struct FlashResult {
  std::vector<Flash> flashes;  // in time order
  std::string reason;          // set when flashes is empty
  int frames = 0;
  bool found() const { return !flashes.empty(); }
};

// Feed every frame in presentation order, then detect().
class FlashDetector {
 public:
  explicit FlashDetector(FlashOptions options = {});
  // BGR (CV_8UC3) or grey (CV_8UC1) frame at its presentation time.
  void add_frame(const cv::Mat& frame, double t_s);
  FlashResult detect() const;

 private:
  FlashOptions options_;
  cv::Size source_;
  std::vector<cv::Rect> cells_px_;  // in source pixels; [0] is the whole frame
  std::vector<double> times_s_;
  std::vector<std::vector<float>> luma_;  // per series (frame, then cells), per frame
};

}  // namespace fbd::vision
