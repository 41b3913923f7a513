#pragma once
// Fine stage: the contact time between I_e and I_s from the intersection of
// the object's per-pixel motion before and after the collision. Flow runs
// from the anchor frame I_e to each of k frames before and after (never along
// a chain, so errors do not add up); each pixel's displacement is fitted
// against time on each side, the two fits are intersected, and the event time
// is the t minimising Σ_p |t − I_p| (the median) after outlier rejection.
#include <string>
#include <vector>

#include "fbd/vision/collision_window.h"
#include "fbd/vision/motion_fit.h"
#include "fbd/vision/object_track.h"
#include "fbd/vision/optical_flow.h"

namespace fbd::vision {

// What is followed through the frames around the contact: the object's pixels
// by optical flow from the anchor frame (the study's way), or the centroid of
// its mask (one point; no flow, so it holds at low frame rates where the
// object moves farther between frames than flow can follow). Auto: see
// FineOptions::masks_exact; boxes alone always get flow (a box's centre
// moves in whole pixels).
enum class TrackSource { kAuto, kFlow, kCentroid };
std::string to_string(TrackSource source);
TrackSource parse_track_source(const std::string& name);  // auto, flow, centroid

enum class EventQuality { kGood, kFair, kPoor };
std::string to_string(EventQuality quality);

struct FineOptions {
  int k = 3;  // frames on each side (the study's best)
  FitModel fit = FitModel::kAuto;
  TrackSource track = TrackSource::kAuto;
  // The masks are exact (hand-drawn, simulated): auto then takes the centroid
  // at every frame rate. Automatic masks wobble at their edges, and per-pixel
  // flow, which follows the object's texture, times them better while the
  // object stays within half its size of the anchor frame (where
  // detect_video_events registered the object's image, it takes the
  // centroid track on those positions instead).
  bool masks_exact = false;
  double readout_s = 0.0;     // rolling shutter: row r is read readout·r/H after row 0
  double exposure_s = 0.0;    // a row's sample time is the middle of its exposure
  int roi_margin_px = 16;     // around the union of the object's boxes
  int max_pixels = 3000;      // object pixels used (evenly subsampled)
  double max_miss_px = 1.5;   // a pixel whose fits pass farther apart is dropped
  double outlier_mads = 3.0;  // rejection beyond this many robust spreads
  // A point whose velocity changes by less than this share of its incoming
  // step per frame has no contact to time (two near-parallel fits meet anywhere).
  double min_change_ratio = 0.25;
  // Centroid track: the share of the speed into the surface a contact must
  // take away (the velocity jump's direction stands for the surface's normal).
  double min_normal_stop = 0.75;
  // Soft contacts: the share of pixels farthest along the incoming motion
  // taken as the contact side, and how far (× the incoming step) the contact
  // side in I_s must lie beyond the motion after it to count as in contact.
  double contact_side_share = 0.25;
  double soft_excess_ratio = 0.2;
  bool detect_soft_contact = false;
  // Centroid track with the shared fit: look for a frame that shows a soft
  // body still on the surface (off both motions, on the surface's side), and
  // time the contact's start from the leading edge instead of the centroids'
  // meeting, which lies e·D/(1+e) into a contact of duration D. Such a frame
  // counts when it lies this far off both motions (px; or more, see the .cc).
  bool find_dwell = true;
  double dwell_min_px = 0.3;
};

struct VideoEvent {
  double t_video_s = 0;  // contact time on the clip's timeline
  // Flow: robust spread (1.4826·MAD) of the per-pixel times. Centroid: the
  // fit residual over the change of velocity (how far the time can slide).
  double uncertainty_s = 0;
  EventQuality quality = EventQuality::kPoor;
  int frame_before = -1;                         // I_e
  int frame_after = -1;                          // I_s
  FlowBackend flow_backend = FlowBackend::kDis;  // meaningful when track is flow
  TrackSource track = TrackSource::kCentroid;    // the one used (never auto)
  FitModel fit = FitModel::kShared;              // the one used (never auto)
  int pixels_used = 0;                           // inliers behind the median
  double inlier_share = 0;    // of the moving pixels asked (the contact side under the rest rule)
  bool rests_after = false;   // timed as a landing (the body stays on the surface after)
  bool soft_contact = false;  // I_s lay within the contact (timed from the contact side)
};

struct FineResult {
  bool found = false;
  VideoEvent event;
  std::string reason;  // why not, when !found
  // −1 / +1 when the motions met before I_e / after I_s: the contact lies in
  // a neighbouring window (the coarse split was a frame off); else 0.
  int shift = 0;
};

FineResult intersect_motion(const std::vector<ObjectFrame>& frames, const CollisionWindow& window,
                            OpticalFlow& flow, const FineOptions& options = {});

}  // namespace fbd::vision
