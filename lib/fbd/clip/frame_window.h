#pragma once
// Stage 3a: the decoded frames of a window of a recording, with their real
// presentation times, and the frames a slower camera would have captured.
#include <opencv2/core.hpp>
#include <vector>

#include "fbd/io/media_reader.h"
#include "fbd/vision/reference_span.h"

namespace fbd::clip {

struct FrameWindow {
  std::vector<double> t_s;   // presentation times, increasing
  std::vector<cv::Mat> bgr;  // CV_8UC3, source resolution
  // The pictures each frame was predicted from, over the decoded range
  // (empty: unknown, as for frames that did not come from a decoder).
  std::vector<vision::ReferenceSpan> references;
  // Sparse frames from before the window, for the segmentation's picture of
  // the scene before the contact alone (a body that stops dead rests in
  // most of the window's frames): `earlier_spacing_s` apart, increasing.
  std::vector<double> earlier_t_s;
  std::vector<cv::Mat> earlier_bgr;
  double earlier_spacing_s = 0;

  size_t size() const { return t_s.size(); }
  bool empty() const { return t_s.empty(); }
  // Index of the frame nearest `t` (0 for an empty window).
  size_t nearest_frame(double t) const;
  // The frames at `indices`, in that order (the earlier frames kept).
  FrameWindow select(const std::vector<size_t>& indices) const;
  // The scene before `t_s`: the earlier frames and the window's own frames
  // before `t_s`, thinned to the earlier frames' spacing (the whole span
  // evenly, so a long stretch of the window does not outweigh it).
  std::vector<cv::Mat> frames_before(double t_s) const;
};

// Frames with t in [t0_s, t1_s].
FrameWindow decode_window(io::MediaReader& reader, double t0_s, double t1_s);

// Adds to `window` the frames of the `span_s` before it, one per
// `spacing_s` (none when span_s <= 0 or the window starts the clip).
void decode_earlier(io::MediaReader& reader, double span_s, double spacing_s, FrameWindow& window);

// The frames of `window` a camera at `fps` (<= 0: the source rate) would have captured, thinned on
// their real times, on the grid of frames `period_s` apart that passes
// through `grid_t_s` (so a wider window's thinning shares its frames with a
// narrower one's). Returns indices into `window`.
std::vector<size_t> thin_on_grid(const FrameWindow& window, double fps, double period_s,
                                 double grid_t_s);

}  // namespace fbd::clip
