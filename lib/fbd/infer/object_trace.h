#pragma once
// What a person's drawings of a measurement need from the chain, kept small
// (no frames): where the object was in each frame of an impact's window, and
// at each rate the frames either side of the contact and the fit that timed
// it. The overlay video and the timeline plot draw from these.
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "fbd/vision/motion_fit.h"
#include "fbd/vision/motion_intersection.h"
#include "fbd/vision/moving_region.h"

namespace fbd::infer {

struct ObjectTrace {
  std::vector<double> t_s;               // the window's frame times
  std::vector<cv::Point2d> centroid_px;  // the mask's centroid (source pixels)
  std::vector<cv::Rect> box_px;          // empty where the object was not found
  std::vector<bool> found;
  size_t size() const { return t_s.size(); }
};

// `t_s` are the frame times `masks` were made on (same order). A frame whose
// mask is empty but has a box gets the box's centre.
ObjectTrace trace_object(const std::vector<double>& t_s, const vision::MovingRegion& masks);

// One rate's contact: the frames either side of it (empty when the search
// was widened beyond the window and the frame is not in it) and how it was fitted.
struct ContactSplit {
  int fps = 0;
  double t_video_s = 0;
  std::optional<double> t_frame_before_s, t_frame_after_s;
  vision::FitModel fit = vision::FitModel::kShared;
  vision::TrackSource track = vision::TrackSource::kCentroid;
};

// One impact as one method saw it.
struct EventTrace {
  int index = 0;       // the impact (MeasuredEvent::index)
  std::string method;  // physics or learned
  ObjectTrace object;
  std::vector<ContactSplit> contacts;  // the rates that found a contact
  const ContactSplit* at_fps(int fps) const;
};

// The trace refitted around one rate's contact the way a person can see it:
// the samples of each side within a few of the rate's frames of the split
// (at least three), fitted with the contact's model and met.
struct TraceFit {
  bool ok = false;
  double t_ref_s = 0;       // the paths' τ = t − t_ref_s
  vision::Meeting meeting;  // the paths before and after and where they meet
  double t_meet_s = 0;
  std::vector<size_t> before, after;  // the trace samples each side was fitted to
};
TraceFit fit_trace(const ObjectTrace& trace, const ContactSplit& contact);

}  // namespace fbd::infer
