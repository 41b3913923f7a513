#pragma once
// Coarse stage: from the object's tracked positions, find each collision as
// the pair of frames (I_e, I_s) it happened between. The velocity v_t,
// acceleration a_t = v_t − v_{t−1} and its change δa_t = a_t − a_{t−1} are
// computed on the real timestamps; a contact shows as a large δa at the first
// frame after it, while free fall (constant a) gives δa ≈ 0.
#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace fbd::vision {

struct CollisionWindow {
  int frame_before = -1;  // I_e: last frame before the contact
  int frame_after = -1;   // I_s: first frame after it
  double delta_a_px =
      0;  // |δa| at I_s, as the miss (px) of a quadratic through the three frames before
  double speed_in_px_s = 0;  // object speed entering the contact
  // The object seems to rest from I_s on (slow steps after the contact), or
  // I_s lies within a soft contact. A guess: a low hop steps slowly too, and
  // the fine stage weighs both readings where it has the frames.
  bool rests_after = false;
  // The clip's steady acceleration (gravity in the image; px/s², zero when
  // unknown): the fine stage's model of free flight where one side of the
  // contact has too few frames to measure it (a rest after a low hop).
  cv::Point2d steady_accel_px_s2{0, 0};
  // Frames a side of the lines that found it: more than three for an object
  // too slow to show its contact over three (the fine stage follows as many).
  int side_frames = 3;
};

struct CoarseOptions {
  double min_delta_a_px = 0.5;  // px per frame: below this a change of motion is tracking noise
  double noise_factor = 4.0;    // threshold also ≥ this × the median |δa| (noise)
  double min_speed_px_per_frame = 0.3;  // slower objects are "not moving"
  // The velocity jump must be this share of the incoming step: a bounce
  // gives (1 + e)·v_n, a stop v_n, while a spinning body's centroid wobbles
  // by far less.
  double min_change_ratio = 0.25;
  double rest_ratio = 0.25;  // a step below this share of the incoming one is rest
  // Apparent restitution above this (leaving faster than arriving, along the
  // impulse) is a lift-off or a push, not a passive contact. Raise it to time
  // struck bodies (a kicked ball leaves faster than it came).
  double max_restitution = 1.2;
  // Frames a side of the split's lines, tried in turn until one finds a
  // contact (the floors above are for three and scale with the side).
  std::vector<int> sides{3, 6, 12};
  int min_frames_before = 3;  // consistent frames needed before a contact
  int min_frames_after = 2;   // frames needed after it
  // The noise level is a low quantile of the changes at splits where the
  // object moves. A body that moves for only a few frames before it stops
  // has few such splits, all near its contact, which then sets its own
  // threshold: with fewer moving splits than this, the splits at rest (on
  // the raw positions: their jitter) count too. 0: never. Lower thresholds
  // also admit earlier changes of motion (a release, a hand), which only a
  // narrow prior tells from the contact; the clip chain sets it where the
  // distance is known (docs/roadmap.md).
  int rest_noise_below = 0;
};

struct CoarseResult {
  std::vector<CollisionWindow> windows;
  std::string reason;              // why there is none, when windows is empty
  std::vector<double> delta_a_px;  // per frame (0 where undefined), for plots and checks
};

// positions[i] at t_s[i]; valid[i] false where the object is not (fully) seen.
CoarseResult find_collision_windows(const std::vector<cv::Point2d>& positions,
                                    const std::vector<double>& t_s, const std::vector<bool>& valid,
                                    const CoarseOptions& options = {});

}  // namespace fbd::vision
