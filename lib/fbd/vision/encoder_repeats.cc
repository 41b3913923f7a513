#include "fbd/vision/encoder_repeats.h"

#include <algorithm>
#include <opencv2/core.hpp>

namespace fbd::vision {

std::vector<bool> copied_frames(const std::vector<ObjectFrame>& frames, int margin_px) {
  std::vector<bool> copied(frames.size(), false);
  for (size_t i = 1; i < frames.size(); ++i) {
    const ObjectFrame& a = frames[i - 1];
    const ObjectFrame& b = frames[i];
    if (a.bgr.empty() || b.bgr.empty() || a.bgr.size() != b.bgr.size() ||
        a.bgr.type() != b.bgr.type())
      continue;
    const cv::Rect box_a = object_bbox(a), box_b = object_bbox(b);
    if (box_a.empty() && box_b.empty()) continue;
    cv::Rect box = box_a.empty() ? box_b : box_b.empty() ? box_a : (box_a | box_b);
    box = cv::Rect(box.x - margin_px, box.y - margin_px, box.width + 2 * margin_px,
                   box.height + 2 * margin_px) &
          cv::Rect(0, 0, b.bgr.cols, b.bgr.rows);
    if (box.empty()) continue;
    copied[i] = cv::norm(a.bgr(box), b.bgr(box), cv::NORM_INF) == 0;
  }
  return copied;
}

std::vector<bool> frozen_frames(const std::vector<ObjectFrame>& frames,
                                const std::vector<bool>& valid, const RepeatOptions& options) {
  std::vector<bool> frozen(frames.size(), false);
  if (options.max_run <= 0) return frozen;
  const std::vector<bool> copied = copied_frames(frames, options.margin_px);
  for (size_t i = 0; i < copied.size();) {
    if (!copied[i]) {
      ++i;
      continue;
    }
    size_t end = i;
    while (end < copied.size() && copied[end]) ++end;
    const bool new_pixels_after = end < copied.size();
    // The body's motion over the frames before the run (its first copy shows
    // frame i − 1) and after it: a body that stops dead at a contact is
    // copied from then on, and moved only before.
    auto moved = [&](size_t a, size_t b) {
      b = std::min(b, frames.size() - 1);
      return a < b && valid[a] && valid[b] &&
             cv::norm(object_centroid(frames[b]) - object_centroid(frames[a])) >=
                 options.min_motion_px;
    };
    const size_t steps = static_cast<size_t>(std::max(1, options.motion_frames));
    const bool moving = moved(i - 1 >= steps ? i - 1 - steps : 0, i - 1) && moved(end, end + steps);
    if (new_pixels_after && moving && static_cast<int>(end - i) <= options.max_run)
      for (size_t k = i; k < end; ++k) frozen[k] = true;
    i = end;
  }
  return frozen;
}

}  // namespace fbd::vision
