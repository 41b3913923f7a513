#pragma once
// Masks of the moving object around a collision, made without any labels.
//  1. Stabilise: each frame's dominant (background) motion to the collision
//     frame, a similarity fitted with RANSAC to tracked corners, so a hand-held
//     phone's shake is removed before anything is compared (fitted on every
//     fourth frame first: when none of those moved, the camera stood still).
//  2. Foreground: difference of each stabilised frame to the per-pixel median
//     background, above a multiple of the noise σ measured in that frame.
//     Also the difference to the scene before the contact, where the caller
//     has frames of it (and the pixel changes within the window): a body that
//     stops dead rests in most of the window's frames, so their median holds
//     it where it rests.
//  3. Pick the object: the foreground blob moving fastest (dense optical flow
//     relative to the background) just before the collision frame — the
//     colliding object, not a walking person, a car or a swaying branch.
//  4. Follow it through the sequence: in each frame the foreground component
//     nearest where its velocity predicts it, holes filled. Only where that
//     walk is unsure (it loses the object, or another component lies about
//     as near the prediction) is it walked again with a CSRT tracker,
//     keeping the foreground inside the tracked box; the tracker runs from
//     the collision frame over the unsure frames and a few beyond them.
//  5. Outline: where those masks hold only slivers of a body that moves
//     less than its size (it lies in the median where it stays longest),
//     its outline is cut once and found in every frame (object_outline.h).
//  6. Other bodies: the next fastest blobs are followed the same way (without
//     the tracker), for a caller whose contact timing finds nothing on the
//     fastest one. The fastest blob is often not the one that sounded: a
//     hammer's head dark on a dark ground shows as a sliver at the board,
//     while the hand that holds it moves with it in plain view.
#include <opencv2/core.hpp>
#include <vector>

#include "fbd/vision/object_outline.h"

namespace fbd::vision {

struct MovingRegionOptions {
  int work_width = 480;              // segmentation runs on frames downscaled to this width
  double noise_sigmas = 5.0;         // foreground: difference above this many noise σ
  double min_threshold = 10.0;       // and above this many 8-bit levels (compression noise)
  double min_area_fraction = 2e-5;   // of the working frame; smaller blobs are noise
  int close_px = 2;                  // morphological closing radius (working pixels)
  bool stabilize = true;             // remove the camera's own motion first
  double stabilize_ransac_px = 1.0;  // background corners agree with the fit to this
  bool rest_aware = true;            // frames also differ from the scene before the contact
  int min_before_frames = 6;         // frames that picture it; with fewer, only the window's median
  // Leave out cast shadows: the background darkened by one factor (between
  // these ratios) in every channel, to within the spread. Off by default: a
  // grey body on a grey ground passes the same test (docs/roadmap.md).
  // Grounds darker than shadow_min_level are not tested.
  bool drop_shadows = false;
  double shadow_min_ratio = 0.25;
  double shadow_max_ratio = 0.9;
  double shadow_ratio_spread = 0.06;
  double shadow_min_level = 24;
  int speed_frames = 3;  // frames before the collision that rank the blobs' speeds
  // 6. At most this many bodies in all (1: the fastest only); another is
  // kept when it moves at least other_body_min_speed of the fastest's speed.
  int max_bodies = 3;
  double other_body_min_speed = 0.25;
  bool track = true;         // CSRT where the blob-to-blob walk is unsure (else never)
  int max_track_stride = 4;  // CSRT on every n-th frame (boxes interpolated) while the
                             // object moves less than half its size in n frames
  // 5. The whole object where the difference masks hold part of it
  // (vision/object_outline.h).
  OutlineOptions outline;
};

struct MovingRegion {
  std::vector<cv::Mat>
      masks;  // CV_8UC1, 255 on the object, source resolution; empty Mat when not found
  // Source-resolution boxes, empty when not found; no set pixel of a frame's
  // mask lies outside its box (every maker of a MovingRegion keeps this).
  std::vector<cv::Rect> boxes;
  cv::Rect union_box;  // of all found boxes
  // The camera's motion from each frame to the key frame in source pixels
  // (ObjectFrame::to_reference); empty when the camera stood still.
  std::vector<cv::Matx23d> camera_to_key;
  int found_frames = 0;
  bool tracked = false;  // the walk was unsure and the tracker was used
  // Other moving bodies of the window, fastest first (step 6), each with its
  // own masks, boxes and union box; none has a camera motion or bodies of its
  // own (body_of gives it this region's camera motion).
  std::vector<MovingRegion> other_bodies;
};

// `region` with the masks of its body `body` (0: its own, j: other_bodies[j − 1]);
// the result has no other bodies.
MovingRegion body_of(const MovingRegion& region, size_t body);

// `key_frame` is the frame nearest the collision (from the sound onset).
// `before_bgr`: frames of the same view from before the collision, spread
// over a longer span than the window (empty: the window's median alone).
MovingRegion segment_moving_region(const std::vector<cv::Mat>& frames_bgr, size_t key_frame,
                                   const MovingRegionOptions& options = {},
                                   const std::vector<cv::Mat>& before_bgr = {});

// A working-size mask (CV_8UC1) at the source size, exactly as a bilinear
// cv::resize thresholded at 127 gives it, but computed only around the
// mask; `box` gets the result's bounding box. Empty when nothing is set.
cv::Mat upscale_mask(const cv::Mat& work_mask, cv::Size src, cv::Rect* box);

// Intersection over union of two binary masks (non-zero = set); 1 when both are empty.
double mask_iou(const cv::Mat& a, const cv::Mat& b);

}  // namespace fbd::vision
