#pragma once
// Motion of the collision bodies over a clip, with exact contact times.
//
// World frame (metres): the camera sits at the origin; x points right, y points
// DOWN (along gravity) and z points forward, horizontally. The ground is the
// plane y = ground_y_m (the camera's height above the floor). Rotation is a
// roll about +z: a positive angle turns +x toward +y (clockwise on screen), so
// a ball rolling toward +x has a growing angle.
//
// Contact times are solved analytically (or by bisection to 1e-12 s where a
// spinning box makes the lowest point depend on the angle); they are never
// rounded to video frames.
#include <Eigen/Core>

#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "fbd/sim/catalog.h"
#include "fbd/sim/rng.h"

namespace fbd::sim {

struct Pose {
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();  // body centre
  double roll_rad = 0.0;
  double squash = 1.0;  // vertical scale about the contact (< 1 while compressed)
  bool visible = true;
  // Hip (walking) or hand (hammer) the limb is drawn from; unset for objects.
  bool has_anchor = false;
  Eigen::Vector3d anchor_m = Eigen::Vector3d::Zero();

  // Horizontal widening that goes with a squash (volume roughly kept).
  double stretch() const;
};

enum class ContactKind { kBounce, kSettle, kHeelStrike, kHammerStrike };
std::string to_string(ContactKind kind);

struct Contact {
  double t_s = 0.0;                                      // first touch
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();  // touching point on the ground
  double impact_speed_mps = 0.0;                         // normal (vertical) speed at touch
  ContactKind kind = ContactKind::kBounce;
  int body = 0;
  double restitution = 0.0;  // applied at this contact (0 when it came to rest)
  double duration_s = 0.0;   // how long the surfaces stay together
};

// Implementation interface; users hold a Trajectory.
class TrajectoryModel {
 public:
  virtual ~TrajectoryModel() = default;
  virtual Pose pose(double t_s, int body) const = 0;
};

class Trajectory {
 public:
  Trajectory(MotionKind kind, std::vector<ObjectSpec> bodies, double ground_y_m,
             std::shared_ptr<const TrajectoryModel> model, std::vector<Contact> contacts);

  MotionKind kind() const { return kind_; }
  int body_count() const { return static_cast<int>(bodies_.size()); }
  // What each body is (shape, size, pattern). Body 0 is the main one.
  const ObjectSpec& body(int index) const { return bodies_.at(index); }
  // Limb drawn from the pose's anchor (leg, handle); empty name when none.
  const ObjectSpec& limb() const { return limb_; }
  void set_limb(ObjectSpec limb) { limb_ = std::move(limb); }
  double ground_y_m() const { return ground_y_m_; }

  Pose pose(double t_s, int body = 0) const;
  // All contacts of all bodies, sorted by time.
  const std::vector<Contact>& contacts() const { return contacts_; }

  // Height of the body's lowest point above the ground (0 while touching).
  double clearance_m(double t_s, int body = 0) const;

 private:
  MotionKind kind_;
  std::vector<ObjectSpec> bodies_;
  ObjectSpec limb_;
  double ground_y_m_;
  std::shared_ptr<const TrajectoryModel> model_;
  std::vector<Contact> contacts_;
};

// Distance from a body's centre down to its lowest point at a roll angle,
// before squash.
double lowest_point_offset_m(const ObjectSpec& spec, double roll_rad);

// ---- Free fall with bounces, then rolling or sliding to rest ----------------
struct DropParams {
  double ground_y_m = 1.4;            // camera height above the floor
  double depth_m = 5.0;               // z of the object
  double x_m = 0.0;                   // lateral position at release
  double drop_height_m = 1.0;         // lowest point above the floor at release
  double release_s = 0.05;            // held still before this
  double horizontal_speed_mps = 0.2;  // along x at release (signed)
  double forward_speed_mps = 0.0;     // along z at release (signed)
  double initial_roll_rad = 0.0;
  // Initial spin (rad/s); NaN draws it from the object's spin range with a random sign.
  double spin_radps = std::numeric_limits<double>::quiet_NaN();
  double restitution_jitter = 0.05;  // each bounce's restitution × U(1 ± jitter)
  int max_bounces = 12;
  double min_bounce_speed_mps = 0.3;  // below this the object stays on the floor
  double gravity_mps2 = 9.81;
  double settle_s = 0.08;  // a box tips onto its nearest face over this long
  double end_s = 10.0;     // motion is simulated up to this time
};

// Throws fbd::Error (input) for non-physical parameters.
Trajectory make_drop_trajectory(const ObjectSpec& spec, const DropParams& params, Rng& rng);

// ---- Walking: two shoes with heel strikes ------------------------------------
struct WalkParams {
  double ground_y_m = 1.4;
  double depth_m = 5.0;             // z midway between the feet
  double foot_separation_m = 0.18;  // z distance between the two feet
  double start_x_m = -1.0;          // hip x at t = 0
  int direction = 1;                // +1 walks toward +x, -1 toward -x
  double first_strike_s = 0.15;     // first heel strike (near foot)
  double cycle_s = 1.1;             // one foot's gait cycle (two steps)
  double stride_m = 1.4;            // one foot's advance per cycle
  double swing_fraction = 0.4;      // share of the cycle the foot is in the air
  double heel_speed_min_mps = 0.3;  // vertical heel speed at strike, drawn per step
  double heel_speed_max_mps = 0.7;
  double heel_forward_speed_mps = 0.4;  // forward heel speed at strike
  double heel_slide_s = 0.03;           // time for the heel to stop after the strike
  double strike_pitch_rad = 0.3;        // toe-up angle at the strike
  double foot_flat_s = 0.1;             // time from heel strike to flat foot
  double hip_height_m = 0.9;
  double timing_jitter = 0.02;  // each cycle length × U(1 ± jitter)
  double end_s = 10.0;
};

Trajectory make_walking_trajectory(const HumanMotionSpec& motion, const WalkParams& params,
                                   Rng& rng);

// ---- Hammer strikes on the floor --------------------------------------------
struct HammerParams {
  double ground_y_m = 1.4;
  double depth_m = 5.0;
  double hand_x_m = 0.0;         // pivot (hand) x
  int direction = 1;             // head on the +x (1) or -x (-1) side of the hand
  double handle_length_m = 0.3;  // hand to head centre
  double raise_angle_rad = 1.2;  // how far the head is lifted between strikes
  double first_strike_s = 0.3;
  double interval_s = 0.7;            // mean time between strikes
  double interval_jitter = 0.1;       // × U(1 ± jitter)
  double impact_speed_min_mps = 3.0;  // head speed at contact, drawn per strike
  double impact_speed_max_mps = 7.0;
  double rebound = 0.15;  // head angular speed after / before contact
  double lift_s = 0.3;    // contact to fully raised
  double end_s = 10.0;
};

Trajectory make_hammer_trajectory(const HumanMotionSpec& motion, const HammerParams& params,
                                  Rng& rng);

}  // namespace fbd::sim
