#include "fbd/vision/pixel_median.h"

#include <algorithm>
#include <array>
#include <cstdint>

#include "fbd/core/error.h"
#include "fbd/core/parallel.h"

namespace fbd::vision {

// The per-pixel median of 8-bit frames: the value of rank n/2 (the upper
// middle of an even count), found one bit at a time from the top, each bit
// set where fewer than rank + 1 frames lie below the value so far with it
// set. Eight passes of comparisons that vectorise across a row, instead of a
// selection per pixel over values gathered from n frames.
cv::Mat median_of_frames(const std::vector<cv::Mat>& gray) {
  if (gray.empty()) throw_internal_error("median_of_frames", "no frames");
  for (const cv::Mat& g : gray)
    if (g.type() != CV_8UC1 || g.size() != gray[0].size())
      throw_internal_error("median_of_frames", "frames differ in size or are not 8-bit gray");
  const int rows = gray[0].rows, cols = gray[0].cols;
  const size_t n = gray.size();
  const size_t rank = n / 2;
  cv::Mat bg(rows, cols, CV_8UC1);
  // Bands of rows, each with its own counters.
  const int band = 16;
  parallel_items((rows + band - 1) / band, [&](int64_t b) {
    const cv::Range range(static_cast<int>(b) * band,
                          std::min(rows, static_cast<int>(b + 1) * band));
    std::vector<uint32_t> below(static_cast<size_t>(cols));
    std::vector<uint8_t> candidate(static_cast<size_t>(cols));
    for (int y = range.start; y < range.end; ++y) {
      uint8_t* out = bg.ptr<uint8_t>(y);
      std::fill(out, out + cols, uint8_t{0});
      for (int bit = 7; bit >= 0; --bit) {
        const auto step = static_cast<uint8_t>(1u << bit);
        for (int x = 0; x < cols; ++x) candidate[x] = out[x] | step;
        std::fill(below.begin(), below.end(), 0u);
        for (size_t k = 0; k < n; ++k) {
          const uint8_t* v = gray[k].ptr<uint8_t>(y);
          for (int x = 0; x < cols; ++x) below[x] += v[x] < candidate[x];
        }
        for (int x = 0; x < cols; ++x)
          if (below[x] <= rank) out[x] = candidate[x];
      }
    }
  });
  return bg;
}

// Median of a one-channel 8-bit or float image's values (the value of rank
// count/2). 8-bit images by their histogram.
double median_value(const cv::Mat& m) {
  const size_t count = m.total() * static_cast<size_t>(m.channels());
  if (count == 0) return 0;
  if (m.depth() == CV_8U) {
    std::array<size_t, 256> histogram{};
    const cv::Mat flat = m.isContinuous() ? m.reshape(1, 1) : m.clone().reshape(1, 1);
    const uint8_t* p = flat.ptr<uint8_t>(0);
    for (size_t i = 0; i < count; ++i) ++histogram[p[i]];
    size_t cumulative = 0;
    for (int v = 0; v < 256; ++v) {
      cumulative += histogram[static_cast<size_t>(v)];
      if (cumulative > count / 2) return v;
    }
  }
  cv::Mat flat;
  m.reshape(1, 1).convertTo(flat, CV_32F);
  auto* p = flat.ptr<float>(0);
  std::nth_element(p, p + flat.cols / 2, p + flat.cols);
  return p[flat.cols / 2];
}

}  // namespace fbd::vision
