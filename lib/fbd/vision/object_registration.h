#pragma once
// Sub-pixel positions of the object by registering its image between frames
// instead of averaging its mask's pixels. An automatic mask gains and loses a
// pixel or two of outline from frame to frame (encoder noise, texture beside
// the object), which moves its centroid by up to a pixel while a far object
// at a high rate moves a fraction of one; the object's image itself moves
// rigidly. A template of the object (its mask's box in a reference frame,
// weighted by that one mask) is found in every frame: masked normalised
// cross-correlation for the whole pixel, then Gauss–Newton on a shift, a
// turn (a spinning ball), a gain and an offset for the fraction. Where the
// template no longer matches well (rotation, blur, a change of shading) the
// last matched frame becomes the reference; a frame that matches no
// reference keeps its mask centroid.
#include <opencv2/core.hpp>
#include <vector>

#include "fbd/vision/object_track.h"

namespace fbd::vision {

struct RegistrationOptions {
  int margin_px = 3;  // around the reference mask's box: the outline's gradient lies there
  int search_px = 2;  // whole pixels searched around each predicted position
  // A frame whose match with its reference correlates below this keeps its
  // mask centroid; below `reanchor_correlation` the reference moves on.
  double min_correlation = 0.8;
  double reanchor_correlation = 0.95;
  // The reference also moves on once the object has moved this share of its
  // size from it (what lies inside the box changes).
  double max_shift_ratio = 0.5;
  // A match farther than this share of the object's size (or 2 px) from the
  // frame's mask centroid is some other texture (a template that slid onto
  // the background): the frame keeps its centroid. A tumbling body's texture
  // wanders about its silhouette's centre by less.
  double max_centroid_gap_ratio = 0.5;
  // Frames a side whose registered positions place an unregistered frame's
  // centroid on the track (so that falling back makes no jump).
  int fallback_frames = 4;
  double blur_sigma_px = 0.8;  // pre-smoothing: encoder noise, and a wider basin for the fit
  int max_iterations = 15;
  // Rounds of keeping only the template's pixels that move with the object
  // (an automatic mask also holds the ground a slow body sweeps); 0: off.
  int layer_rounds = 2;
  // A pixel is left out when the unmoved frames explain it this much better
  // (their squared residuals this share of the moved frames').
  double static_ratio = 0.5;
};

struct RegisteredTrack {
  // Per frame, the object's centre (0, 0 where not seen): where the masks'
  // centroids put it on average, moved with the registered image. A frame
  // that matched no reference has its centroid, moved by the gap between
  // centroids and registered positions in the frames around it.
  std::vector<cv::Point2d> positions;
  std::vector<bool> registered;     // matched a reference
  std::vector<double> correlation;  // with its reference (1 at the first, 0 not matched)
  std::vector<double> angle_rad;    // turned since the first reference
};

// `valid[i]`: the object is seen in frames[i] (object_in_view). Frames
// without a mask (a box only: no outline to weigh a template with) are left
// out like frames where the object is not seen.
RegisteredTrack register_object(const std::vector<ObjectFrame>& frames,
                                const std::vector<bool>& valid,
                                const RegistrationOptions& options = {});

// A template's motion: its pivot moves by `shift` and it turns by `angle_rad`
// about it.
struct RigidMotion {
  cv::Point2d shift{0, 0};
  double angle_rad = 0;
};

// The rigid motion that best maps `templ` (CV_32F, its top-left pixel at
// `origin` in the reference frame, weighted by `weight` of its size) onto
// `image` (CV_32F, same coordinates), turning about `pivot`: Gauss–Newton
// from *motion, with a gain and an offset for the brightness. Returns the
// weighted correlation of the match (−1 when the fit fails).
double refine_motion(const cv::Mat& image, const cv::Mat& templ, const cv::Mat& weight,
                     const cv::Point2d& origin, const cv::Point2d& pivot, RigidMotion* motion,
                     int max_iterations = 15);

}  // namespace fbd::vision
