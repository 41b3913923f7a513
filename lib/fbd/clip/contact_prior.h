#pragma once
// Stage 2: where the contact can lie, given the onset of its sound. Light is
// instant and sound is not, so the contact comes before the onset by the
// flight time d/v. With a known distance (the builder, from the LiDAR scan or
// the manifest) that time is known to within a gate; on a new recording only
// the largest plausible distance bounds it. Every later stage reads the prior
// instead of a distance, so the same code runs with and without one.
#include <string>
#include <vector>

namespace fbd::clip {

enum class PriorKind {
  kKnownDistance,  // contact ≈ onset − d/v; detections within the gate of it count
  kMaxDistance,    // contact in [onset − d_max/v, onset]
};

std::string to_string(PriorKind kind);

struct ContactPrior {
  PriorKind kind = PriorKind::kMaxDistance;
  double t_onset_s = 0;
  // The contact is expected in [t_earliest_s, t_latest_s] (one instant with a
  // known distance); a detection up to gate_s outside still counts.
  double t_earliest_s = 0, t_latest_s = 0;
  double gate_s = 0;
  // Every impact onset of the recording (max-distance prior): the delay that
  // puts the contact before this onset must put the window's other contacts
  // before theirs too, which tells the colliding contact from the others.
  std::vector<double> onsets_s;

  // The middle of the expected span: the key frame for segmentation.
  double t_key_s() const { return 0.5 * (t_earliest_s + t_latest_s); }
  // How far `t_s` lies outside the expected span (0 inside it).
  double outside_s(double t_s) const;
  bool admits(double t_s) const { return outside_s(t_s) <= gate_s; }
};

// Builder: contact at onset − distance/v, detections within gate_s of it.
// Throws fbd::Error (input) for a negative distance, speed <= 0 or gate < 0.
ContactPrior prior_from_distance(double t_onset_s, double distance_m, double speed_mps,
                                 double gate_s);

// A recording without a distance: the contact is at most max_distance/v
// before the onset and not after it; slack_s admits a detector's timing
// error on either side. Throws fbd::Error (input) for max distance <= 0,
// speed <= 0 or slack < 0.
ContactPrior prior_from_max_distance(double t_onset_s, double max_distance_m, double speed_mps,
                                     double slack_s);

// The frames to decode around a prior: `before_s` ahead of its earliest
// contact and `after_s` past its latest.
struct TimeSpan {
  double t0_s = 0, t1_s = 0;
};
TimeSpan window_around(const ContactPrior& prior, double before_s, double after_s);

}  // namespace fbd::clip
