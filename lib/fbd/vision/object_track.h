#pragma once
// Where the sounding object is in each frame: a mask (from the dataset's masks
// or a segmenter) or a bounding box (from a tracker), with its centroid.
#include <cmath>
#include <limits>
#include <opencv2/core.hpp>
#include <vector>

#include "fbd/vision/reference_span.h"

namespace fbd::vision {

struct ObjectFrame {
  cv::Mat bgr;     // CV_8UC3
  double t_s = 0;  // real presentation time (row 0 starts exposing)
  cv::Mat mask;    // CV_8UC1, non-zero on the object; may be empty when bbox is set
  cv::Rect bbox;   // used when mask is empty; empty when the object is not seen
  // No set pixel of `mask` lies outside this box (empty: unknown). The mask
  // is a whole frame for a few hundred pixels of object: with a bound, the
  // functions below scan only the box.
  cv::Rect mask_bound;
  // The object's position when known more precisely than its mask's centroid
  // (object_registration.h); NaN where the centroid stands.
  cv::Point2d position{std::numeric_limits<double>::quiet_NaN(),
                       std::numeric_limits<double>::quiet_NaN()};
  bool has_position() const { return std::isfinite(position.x) && std::isfinite(position.y); }
  // The camera's own motion: maps this frame's pixels onto a reference
  // frame's (the segmenter's key frame). A hand-held phone shakes by as much
  // as a far object moves, so the timing compares positions in these
  // coordinates. Identity for a still camera or where it is not known.
  cv::Matx23d to_reference{1, 0, 0, 0, 1, 0};
  // The pictures the encoder predicted this frame from (reference_span.h).
  ReferenceSpan references;
};

// A point of frame `f` in the reference frame's pixels (f.to_reference).
inline cv::Point2d in_reference(const ObjectFrame& f, const cv::Point2d& p) {
  const cv::Matx23d& a = f.to_reference;
  return {a(0, 0) * p.x + a(0, 1) * p.y + a(0, 2), a(1, 0) * p.x + a(1, 1) * p.y + a(1, 2)};
}

// The object's pixels in frame `f`: its mask, else a filled ellipse inscribed
// in its bbox; empty when neither is set.
cv::Mat object_mask(const ObjectFrame& f);

// Bounding box of the mask (or the bbox when there is no mask).
cv::Rect object_bbox(const ObjectFrame& f);

// Whether the object is fully in view: some pixels, and not touching the frame
// border (a cut-off object has a biased centroid).
bool object_in_view(const ObjectFrame& f, int min_pixels = 12);

// Centroid of the object's pixels, in pixels (its `position` when set).
cv::Point2d object_centroid(const ObjectFrame& f);

// Centroid of a mask's set pixels, scanning only `bound` (empty: the whole
// mask; no set pixel lies outside it). False when none is set.
bool mask_centroid(const cv::Mat& mask, const cv::Rect& bound, cv::Point2d* centroid);

// Follows the object boxed by `initial_bbox` in frames[start] through all
// frames (forwards and backwards) with OpenCV's CSRT tracker. Frames where it
// loses the object get an empty rect. Throws fbd::Error (input) for an empty
// box or one outside the frame.
std::vector<cv::Rect> track_object(const std::vector<cv::Mat>& frames_bgr, size_t start,
                                   cv::Rect initial_bbox);

}  // namespace fbd::vision
