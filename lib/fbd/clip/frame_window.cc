#include "fbd/clip/frame_window.h"

#include <cmath>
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
  for (size_t i : indices) {
    out.t_s.push_back(t_s[i]);
    out.bgr.push_back(bgr[i]);
  }
  return out;
}

FrameWindow decode_window(io::MediaReader& reader, double t0_s, double t1_s) {
  FrameWindow w;
  reader.for_each_frame(
      [&](io::VideoFrame& f) {
        w.t_s.push_back(f.t_s);
        w.bgr.push_back(std::move(f.bgr));
        return true;
      },
      t0_s, t1_s);
  return w;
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
