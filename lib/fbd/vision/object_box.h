#pragma once
// Boxes around the object: hand-drawn ones that confine the automatic masks,
// and the square crop the correspondence network sees.
#include <opencv2/core.hpp>
#include <vector>

#include "fbd/vision/moving_region.h"

namespace fbd::vision {

// A hand-drawn object box (source pixels) at one frame time.
struct ObjectBox {
  double t_video_s = 0;
  int x = 0, y = 0, width = 0, height = 0;
};

// The box at `t_s`: linear between the given boxes (sorted by time), the
// nearest one outside them. `boxes` must not be empty.
ObjectBox box_at(const std::vector<ObjectBox>& boxes, double t_s);

// Hand-drawn boxes win over the automatic masks: the foreground inside each
// frame's box, or the whole box where the automatic mask found nothing there.
void confine_to_boxes(MovingRegion& region, const std::vector<ObjectBox>& boxes,
                      const std::vector<double>& t_s, cv::Size frame);

// A square of at least `min_side` pixels, 1.25 times the object's larger side,
// centred on it and kept inside the frame (the frame's centre when `object`
// is empty).
cv::Rect square_crop(const cv::Rect& object, cv::Size frame, int min_side);

}  // namespace fbd::vision
