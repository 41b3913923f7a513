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
#include "fbd/vision/object_track.h"
#include "fbd/vision/optical_flow.h"

namespace fbd::vision {

enum class FitModel { kLinear, kQuadratic };
std::string to_string(FitModel model);
FitModel parse_fit_model(const std::string& name);  // linear, quadratic

enum class EventQuality { kGood, kFair, kPoor };
std::string to_string(EventQuality quality);

struct FineOptions {
  int k = 3;  // frames on each side (the study's best)
  FitModel fit = FitModel::kLinear;
  double readout_s = 0.0;     // rolling shutter: row r is read readout·r/H after row 0
  double exposure_s = 0.0;    // a row's sample time is the middle of its exposure
  int roi_margin_px = 16;     // around the union of the object's boxes
  int max_pixels = 3000;      // object pixels used (evenly subsampled)
  double max_miss_px = 1.5;   // a pixel whose fits pass farther apart is dropped
  double outlier_mads = 3.0;  // rejection beyond this many robust spreads
  // Soft contacts: the share of pixels farthest along the incoming motion
  // taken as the contact side, and how far (× the incoming step) the contact
  // side in I_s must lie beyond the motion after it to count as in contact.
  double contact_side_share = 0.25;
  double soft_excess_ratio = 0.2;
  bool detect_soft_contact = false;
};

struct VideoEvent {
  double t_video_s = 0;      // contact time on the clip's timeline
  double uncertainty_s = 0;  // robust spread (1.4826·MAD) of the per-pixel times
  EventQuality quality = EventQuality::kPoor;
  int frame_before = -1;  // I_e
  int frame_after = -1;   // I_s
  FlowBackend flow_backend = FlowBackend::kDis;
  int pixels_used = 0;      // inliers behind the median
  double inlier_share = 0;  // of the moving pixels asked (the contact side under the rest rule)
  bool rests_after = false;
  bool soft_contact = false;  // I_s lay within the contact (timed from the contact side)
};

struct FineResult {
  bool found = false;
  VideoEvent event;
  std::string reason;  // why not, when !found
};

FineResult intersect_motion(const std::vector<ObjectFrame>& frames, const CollisionWindow& window,
                            OpticalFlow& flow, const FineOptions& options = {});

}  // namespace fbd::vision
