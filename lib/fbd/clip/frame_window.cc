#include "fbd/clip/frame_window.h"

#include <cmath>
#include <limits>
#include <utility>

#include "fbd/core/time_base.h"
#include "fbd/vision/decimation.h"

namespace fbd::clip {

size_t FrameWindow::nearest_frame(double t) const {
  if (t_s.empty()) return 0;
  return static_cast<size_t>(FrameTimeline(t_s).nearest_frame(t));
}

FrameWindow FrameWindow::select(const std::vector<size_t>& indices) const {
  FrameWindow out;
  out.earlier_t_s = earlier_t_s;
  out.earlier_bgr = earlier_bgr;
  out.earlier_spacing_s = earlier_spacing_s;
  for (size_t i : indices) {
    out.t_s.push_back(t_s[i]);
    out.bgr.push_back(bgr[i]);
    if (i < references.size()) out.references.push_back(references[i]);
  }
  if (out.references.size() != out.t_s.size()) out.references.clear();
  return out;
}

FrameWindow decode_window(io::MediaReader& reader, double t0_s, double t1_s) {
  FrameWindow w;
  std::vector<bool> bidirectional;
  reader.for_each_frame(
      [&](io::VideoFrame& f) {
        w.t_s.push_back(f.t_s);
        w.bgr.push_back(std::move(f.bgr));
        bidirectional.push_back(f.bidirectional);
        return true;
      },
      t0_s, t1_s, io::MediaReader::FrameUse::kKept);
  w.references = vision::reference_spans(w.t_s, bidirectional);
  return w;
}

std::vector<cv::Mat> FrameWindow::frames_before(double t) const {
  std::vector<cv::Mat> out;
  double last = -std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < earlier_t_s.size() && earlier_t_s[i] < t; ++i) {
    out.push_back(earlier_bgr[i]);
    last = earlier_t_s[i];
  }
  for (size_t i = 0; i < t_s.size() && t_s[i] < t; ++i) {
    if (t_s[i] < last + earlier_spacing_s - 1e-9) continue;
    out.push_back(bgr[i]);
    last = t_s[i];
  }
  return out;
}

void decode_earlier(io::MediaReader& reader, double span_s, double spacing_s, FrameWindow& w) {
  w.earlier_t_s.clear();
  w.earlier_bgr.clear();
  w.earlier_spacing_s = spacing_s;
  if (span_s <= 0 || w.empty()) return;
  const double end = w.t_s.front();
  double last = -std::numeric_limits<double>::infinity();
  reader.for_each_frame(
      [&](io::VideoFrame& f) {
        if (f.t_s >= end - 1e-9) return false;
        if (f.t_s < last + spacing_s - 1e-9) return true;
        last = f.t_s;
        w.earlier_t_s.push_back(f.t_s);
        w.earlier_bgr.push_back(std::move(f.bgr));
        return true;
      },
      end - span_s, end);
}

std::vector<size_t> thin_on_grid(const FrameWindow& window, double fps, double period_s,
                                 double grid_t_s) {
  if (window.empty()) return {};
  // Start on the frame a whole number of periods before the grid's frame.
  const double start =
      grid_t_s - std::floor((grid_t_s - window.t_s.front()) / period_s + 1e-6) * period_s;
  return vision::decimate_frames(window.t_s, fps > 0 ? fps : 1e9, window.nearest_frame(start));
}

}  // namespace fbd::clip
