#include "fbd/vision/flash_event.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <opencv2/imgproc.hpp>

#include "fbd/core/error.h"
#include "fbd/core/stats.h"
#include "fbd/core/strprintf.h"

namespace fbd::vision {
namespace {

struct Step {
  size_t series = 0;
  size_t first_bright = 0;  // frame index
  double step_levels = 0, snr = 0;
};

}  // namespace

FlashDetector::FlashDetector(FlashOptions options) : options_(options) {
  if (options_.grid_cols < 1 || options_.grid_rows < 1 ||
      options_.luma_width_px < options_.grid_cols)
    throw_input_error("flash detector", "the grid needs at least one cell, each a pixel wide");
}

void FlashDetector::add_frame(const cv::Mat& frame, double t_s) {
  if (frame.empty()) return;
  if (source_.empty()) {
    source_ = frame.size();
    const int w = std::min(options_.luma_width_px, source_.width);
    const int h = std::max(
        options_.grid_rows,
        static_cast<int>(std::lround(static_cast<double>(w) * source_.height / source_.width)));
    cells_px_.push_back(cv::Rect(0, 0, w, h));
    for (int r = 0; r < options_.grid_rows; ++r)
      for (int c = 0; c < options_.grid_cols; ++c) {
        const int x0 = c * w / options_.grid_cols, x1 = (c + 1) * w / options_.grid_cols;
        const int y0 = r * h / options_.grid_rows, y1 = (r + 1) * h / options_.grid_rows;
        cells_px_.push_back(cv::Rect(x0, y0, x1 - x0, y1 - y0));
      }
    luma_.resize(cells_px_.size());
  }
  if (frame.size() != source_)
    throw_input_error("flash detector", "frames changed size within one clip");
  // Downscale first: the grey conversion then costs nothing on a 4K frame.
  cv::Mat small;
  cv::resize(frame, small, cells_px_[0].size(), 0, 0, cv::INTER_AREA);
  if (small.channels() == 3) cv::cvtColor(small, small, cv::COLOR_BGR2GRAY);
  for (size_t s = 0; s < cells_px_.size(); ++s)
    luma_[s].push_back(static_cast<float>(cv::mean(small(cells_px_[s]))[0]));
  times_s_.push_back(t_s);
}

FlashResult FlashDetector::detect() const {
  FlashResult result;
  const size_t n = times_s_.size();
  result.frames = static_cast<int>(n);
  if (n < 4) {
    result.reason = "too few frames (" + std::to_string(n) + ") to see a luminance step";
    return result;
  }
  std::vector<Step> steps;
  double largest_snr = 0, largest_t_s = 0;
  std::vector<double> stayed_up_s;
  for (size_t s = 0; s < luma_.size(); ++s) {
    const std::vector<float>& l = luma_[s];
    std::vector<double> diff(n - 1);
    for (size_t i = 1; i < n; ++i) diff[i - 1] = l[i] - l[i - 1];
    // A flash is a few frames of thousands: the MAD ignores them. The floor
    // keeps a perfectly flat (synthetic, or clipped black) series finite.
    const double sigma = std::max(robust_sigma(diff), 1e-3);
    const double threshold = std::max(options_.min_step_sigmas * sigma, options_.min_step_levels);
    for (size_t i = 1; i < n; ++i) {
      // The level before: the median of a few frames, so one noisy frame
      // does not set it. The frame just before is left out: a flash that
      // began during its exposure lit part of it.
      const size_t lo = i >= 7 ? i - 7 : 0, hi = i >= 2 ? i - 1 : i;
      const double base = median(std::vector<double>(l.begin() + lo, l.begin() + hi));
      const double rise = l[i] - base;
      if (rise / sigma > largest_snr) largest_snr = rise / sigma, largest_t_s = times_s_[i];
      if (rise <= threshold) continue;
      size_t first_bright = i;
      if (i >= 2 && l[i - 1] - base > 4 * sigma) first_bright = i - 1;
      // The peak, and whether it falls back below half its step in time.
      double peak = rise;
      size_t k = i + 1;
      bool fell_back = false;
      for (; k < n && times_s_[k] - times_s_[first_bright] <= options_.max_flash_s; ++k) {
        peak = std::max(peak, l[k] - base);
        if (l[k] - base < 0.5 * peak) {
          fell_back = true;
          break;
        }
      }
      if (!fell_back) {
        stayed_up_s.push_back(times_s_[first_bright]);
        // Past this step: it is a new level, not a flash.
        while (k < n && times_s_[k] - times_s_[first_bright] <= options_.max_flash_s) ++k;
        i = k;
        continue;
      }
      if (first_bright >= 1) steps.push_back({s, first_bright, peak, peak / sigma});
      size_t next = k;
      while (next < n && times_s_[next] - times_s_[first_bright] < options_.min_separation_s)
        ++next;
      i = next - 1;
    }
  }
  std::sort(steps.begin(), steps.end(), [](const Step& a, const Step& b) {
    return a.first_bright != b.first_bright ? a.first_bright < b.first_bright : a.series < b.series;
  });
  const double to_src_x = static_cast<double>(source_.width) / cells_px_[0].width;
  const double to_src_y = static_cast<double>(source_.height) / cells_px_[0].height;
  for (size_t a = 0; a < steps.size();) {
    // Steps of the frame and of several cells within the separation are one flash;
    // the earliest bright frame among them is its onset.
    const size_t fb = steps[a].first_bright;
    Flash f;
    cv::Rect cells;
    size_t b = a;
    for (; b < steps.size() &&
           times_s_[steps[b].first_bright] - times_s_[fb] < options_.min_separation_s;
         ++b) {
      if (steps[b].series > 0) cells |= cells_px_[steps[b].series];
      if (steps[b].snr > f.snr) f.snr = steps[b].snr, f.step_levels = steps[b].step_levels;
    }
    if (cells.empty()) cells = cells_px_[0];
    f.box = cv::Rect(static_cast<int>(std::lround(cells.x * to_src_x)),
                     static_cast<int>(std::lround(cells.y * to_src_y)),
                     static_cast<int>(std::lround(cells.width * to_src_x)),
                     static_cast<int>(std::lround(cells.height * to_src_y))) &
            cv::Rect(cv::Point(0, 0), source_);
    f.t_last_dark_s = times_s_[fb - 1];
    f.t_first_bright_s = times_s_[fb];
    f.t_flash_s = 0.5 * (f.t_last_dark_s + f.t_first_bright_s);
    f.uncertainty_s = (f.t_first_bright_s - f.t_last_dark_s) / std::sqrt(12.0);
    result.flashes.push_back(f);
    a = b;
  }
  if (result.flashes.empty()) {
    if (!stayed_up_s.empty())
      result.reason = strprintf(
          "a luminance step at %.3f s stayed up for %.1f s (a light or the scene "
          "changed, not a flash)",
          *std::min_element(stayed_up_s.begin(), stayed_up_s.end()), options_.max_flash_s);
    else
      result.reason = "no luminance step above " + strprintf("%.0f", options_.min_step_sigmas) +
                      " sigma of the frame-to-frame noise in " + std::to_string(n) +
                      " frames (largest " +
                      strprintf("%.1f sigma at %.3f s)", largest_snr, largest_t_s);
  }
  return result;
}

}  // namespace fbd::vision
