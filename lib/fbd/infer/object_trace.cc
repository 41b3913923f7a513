#include "fbd/infer/object_trace.h"

#include <algorithm>
#include <opencv2/imgproc.hpp>

#include "fbd/vision/object_track.h"

namespace fbd::infer {

ObjectTrace trace_object(const std::vector<double>& t_s, const vision::MovingRegion& masks) {
  ObjectTrace out;
  for (size_t k = 0; k < t_s.size(); ++k) {
    const cv::Mat mask = k < masks.masks.size() ? masks.masks[k] : cv::Mat();
    const cv::Rect box = k < masks.boxes.size() ? masks.boxes[k] : cv::Rect();
    cv::Point2d c;
    bool found = vision::mask_centroid(mask, box, &c);  // the box bounds the mask
    if (!found && !box.empty()) {
      // Pixel centres lie on whole coordinates, as the moments' do.
      c = {box.x + 0.5 * (box.width - 1), box.y + 0.5 * (box.height - 1)};
      found = true;
    }
    out.t_s.push_back(t_s[k]);
    out.centroid_px.push_back(c);
    out.box_px.push_back(found ? box : cv::Rect());
    out.found.push_back(found);
  }
  return out;
}

const ContactSplit* EventTrace::at_fps(int fps) const {
  for (const ContactSplit& c : contacts)
    if (c.fps == fps) return &c;
  return nullptr;
}

}  // namespace fbd::infer

namespace fbd::infer {

TraceFit fit_trace(const ObjectTrace& trace, const ContactSplit& contact) {
  TraceFit out;
  out.t_ref_s = contact.t_video_s;
  const double t_before = contact.t_frame_before_s.value_or(contact.t_video_s);
  const double t_after = contact.t_frame_after_s.value_or(contact.t_video_s);
  std::vector<size_t> before, after;
  for (size_t k = 0; k < trace.size(); ++k) {
    if (!trace.found[k]) continue;
    if (trace.t_s[k] <= t_before && trace.t_s[k] < contact.t_video_s) before.push_back(k);
    if (trace.t_s[k] >= t_after && trace.t_s[k] > contact.t_video_s) after.push_back(k);
  }
  if (before.size() < 3 || after.size() < 3) return out;
  // The source frames the rate's k = 3 frames a side span, and at least four.
  const double period_s =
      (trace.t_s.back() - trace.t_s.front()) / std::max<size_t>(1, trace.size() - 1);
  const double span_s = std::max(4.0 * period_s, contact.fps > 0 ? 3.5 / contact.fps : 0.0);
  while (before.size() > 3 && trace.t_s[before.front()] < t_before - span_s)
    before.erase(before.begin());
  while (after.size() > 3 && trace.t_s[after.back()] > t_after + span_s) after.pop_back();

  vision::SplitSamples s;
  for (size_t k : before)
    s.tb.push_back(trace.t_s[k] - out.t_ref_s), s.pb.push_back(trace.centroid_px[k]);
  for (size_t k : after)
    s.ta.push_back(trace.t_s[k] - out.t_ref_s), s.pa.push_back(trace.centroid_px[k]);
  const double lo_s = s.tb.back() - period_s, hi_s = s.ta.front() + period_s;
  out.meeting = vision::meet(s, contact.fit, lo_s, hi_s, std::max(period_s, 1e-4));
  out.ok = out.meeting.ok;
  out.t_meet_s = out.t_ref_s + out.meeting.tau;
  out.before = std::move(before);
  out.after = std::move(after);
  return out;
}

}  // namespace fbd::infer
