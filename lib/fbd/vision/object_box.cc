#include "fbd/vision/object_box.h"

#include <algorithm>
#include <cmath>

namespace fbd::vision {

ObjectBox box_at(const std::vector<ObjectBox>& boxes, double t_s) {
  if (boxes.front().t_video_s >= t_s) return boxes.front();
  if (boxes.back().t_video_s <= t_s) return boxes.back();
  const auto hi = std::upper_bound(boxes.begin(), boxes.end(), t_s,
                                   [](double t, const ObjectBox& b) { return t < b.t_video_s; });
  const ObjectBox& b = *hi;
  const ObjectBox& a = *(hi - 1);
  const double w = (t_s - a.t_video_s) / (b.t_video_s - a.t_video_s);
  auto mix = [&](int p, int q) { return static_cast<int>(std::lround(p + w * (q - p))); };
  ObjectBox out;
  out.t_video_s = t_s;
  out.x = mix(a.x, b.x);
  out.y = mix(a.y, b.y);
  out.width = mix(a.width, b.width);
  out.height = mix(a.height, b.height);
  return out;
}

void confine_to_boxes(MovingRegion& region, const std::vector<ObjectBox>& boxes,
                      const std::vector<double>& t_s, cv::Size frame) {
  region.found_frames = 0;
  region.union_box = cv::Rect();
  for (size_t k = 0; k < t_s.size(); ++k) {
    const ObjectBox b = box_at(boxes, t_s[k]);
    const cv::Rect box =
        cv::Rect(b.x, b.y, b.width, b.height) & cv::Rect(0, 0, frame.width, frame.height);
    cv::Mat mask = cv::Mat::zeros(frame, CV_8UC1);
    if (box.area() > 0) {
      if (!region.masks[k].empty() && cv::countNonZero(region.masks[k](box)) > 0)
        region.masks[k](box).copyTo(mask(box));
      else
        mask(box).setTo(255);
    }
    region.masks[k] = mask;
    region.boxes[k] = box;
    if (box.area() > 0) {
      region.union_box = region.found_frames == 0 ? box : (region.union_box | box);
      ++region.found_frames;
    }
  }
}

cv::Rect square_crop(const cv::Rect& object, cv::Size frame, int min_side) {
  int side =
      std::max(min_side, static_cast<int>(std::ceil(1.25 * std::max(object.width, object.height))));
  side = std::min({side, frame.width, frame.height});
  cv::Point c = object.area() > 0 ? (object.tl() + object.br()) / 2
                                  : cv::Point(frame.width / 2, frame.height / 2);
  int x = std::clamp(c.x - side / 2, 0, frame.width - side);
  int y = std::clamp(c.y - side / 2, 0, frame.height - side);
  return {x, y, side, side};
}

}  // namespace fbd::vision
