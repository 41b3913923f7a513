#include "fbd/sim/trajectory.h"

#include <algorithm>
#include <cmath>
#include <random>

#include "fbd/core/error.h"
#include "fbd/core/math_constants.h"

namespace fbd::sim {
namespace {

double smoothstep(double u) {
  u = std::clamp(u, 0.0, 1.0);
  return u * u * (3.0 - 2.0 * u);
}

// Offset of the lowest point from the centre (x, y; y down) at a roll angle.
Eigen::Vector2d lowest_point_local(const ObjectSpec& spec, double roll_rad) {
  if (spec.shape == Shape::kSphere) return {0.0, spec.radius_m()};
  const Eigen::Vector2d h = spec.half_extents_m();
  const double c = std::cos(roll_rad), s = std::sin(roll_rad);
  Eigen::Vector2d best(0.0, -1e9);
  for (int sx = -1; sx <= 1; sx += 2)
    for (int sy = -1; sy <= 1; sy += 2) {
      const double a = sx * h.x(), b = sy * h.y();
      const Eigen::Vector2d p(a * c - b * s, a * s + b * c);
      if (p.y() > best.y()) best = p;
    }
  return best;
}

void require(bool ok, const std::string& what, const std::string& field,
             const std::string& reason) {
  if (!ok) throw_input_error(what, reason, field);
}

// ---- Drop ------------------------------------------------------------------

struct DropSegment {
  enum Kind { kFlight, kContact, kRest } kind = kFlight;
  double t0 = 0.0;
  Eigen::Vector3d p0 = Eigen::Vector3d::Zero();  // centre at t0
  Eigen::Vector3d v0 = Eigen::Vector3d::Zero();  // velocity at t0
  double theta0 = 0.0;
  double omega = 0.0;
  // Contact: squash shape. Rest: deceleration, stop time and settle target.
  double duration_s = 0.0;
  double squash_depth = 0.0;
  double decel_mps2 = 0.0;
  double stop_s = 0.0;
  double theta_flat = 0.0;
};

class DropModel : public TrajectoryModel {
 public:
  DropModel(ObjectSpec spec, double ground_y_m, double gravity, double release_s, double settle_s,
            Eigen::Vector3d p_release, double theta_release)
      : spec_(std::move(spec)),
        ground_y_m_(ground_y_m),
        g_(gravity),
        release_s_(release_s),
        settle_s_(settle_s),
        p_release_(std::move(p_release)),
        theta_release_(theta_release) {}

  std::vector<DropSegment> segments;

  Pose pose(double t_s, int /*body*/) const override {
    Pose pose;
    if (t_s < release_s_ || segments.empty()) {
      pose.position_m = p_release_;
      pose.roll_rad = theta_release_;
      return pose;
    }
    auto it = std::upper_bound(segments.begin(), segments.end(), t_s,
                               [](double t, const DropSegment& s) { return t < s.t0; });
    const DropSegment& seg = *(it - 1);
    const double s = t_s - seg.t0;
    switch (seg.kind) {
      case DropSegment::kFlight:
        pose.position_m = seg.p0 + seg.v0 * s;
        pose.position_m.y() += 0.5 * g_ * s * s;
        pose.roll_rad = seg.theta0 + seg.omega * s;
        break;
      case DropSegment::kContact: {
        pose.position_m = seg.p0 + seg.v0 * s;
        pose.roll_rad = seg.theta0 + seg.omega * s;
        const double phase = std::clamp(s / seg.duration_s, 0.0, 1.0);
        pose.squash = 1.0 - seg.squash_depth * std::sin(kPi * phase);
        pose.position_m.y() =
            ground_y_m_ - lowest_point_offset_m(spec_, pose.roll_rad) * pose.squash;
        break;
      }
      case DropSegment::kRest: {
        const double sc = std::min(s, seg.stop_s);
        const double speed0 = seg.v0.norm();
        const double dist = speed0 * sc - 0.5 * seg.decel_mps2 * sc * sc;
        const Eigen::Vector3d dir =
            speed0 > 0 ? Eigen::Vector3d(seg.v0 / speed0) : Eigen::Vector3d::Zero();
        pose.position_m = seg.p0 + dir * dist;
        if (spec_.shape == Shape::kSphere) {
          pose.roll_rad = seg.theta0 + dir.x() * dist / spec_.radius_m();
        } else {
          pose.roll_rad = seg.theta0 + (seg.theta_flat - seg.theta0) * smoothstep(s / settle_s_);
        }
        pose.position_m.y() = ground_y_m_ - lowest_point_offset_m(spec_, pose.roll_rad);
        break;
      }
    }
    return pose;
  }

 private:
  ObjectSpec spec_;
  double ground_y_m_;
  double g_;
  double release_s_;
  double settle_s_;
  Eigen::Vector3d p_release_;
  double theta_release_;
};

// Clearance of the lowest point during a flight that starts at (y0, vy0, theta0, omega).
struct FlightGap {
  const ObjectSpec& spec;
  double ground_y, y0, vy0, theta0, omega, g;
  double operator()(double s) const {
    const double y = y0 + vy0 * s + 0.5 * g * s * s;
    return ground_y - lowest_point_offset_m(spec, theta0 + omega * s) - y;
  }
};

// First s > 0 where the lowest point reaches the floor; +inf when none before max_s.
double first_touch(const FlightGap& gap, double max_s) {
  if (gap.spec.shape == Shape::kSphere || gap.omega == 0.0) {
    // Quadratic in s: 0.5 g s^2 + vy0 s - c = 0, c = clearance at s = 0.
    const double c = gap.ground_y - lowest_point_offset_m(gap.spec, gap.theta0) - gap.y0;
    if (gap.g <= 0.0) {
      if (gap.vy0 <= 0.0) return INFINITY;
      return c / gap.vy0;
    }
    const double disc = gap.vy0 * gap.vy0 + 2.0 * gap.g * c;
    return (-gap.vy0 + std::sqrt(std::max(disc, 0.0))) / gap.g;
  }
  const double step = 2.5e-4;
  double lo = 0.0;
  for (double s = step; s <= max_s; s += step) {
    if (gap(s) <= 0.0) {
      double hi = s;
      for (int i = 0; i < 80 && hi - lo > 1e-13; ++i) {
        const double mid = 0.5 * (lo + hi);
        (gap(mid) > 0.0 ? lo : hi) = mid;
      }
      return hi;
    }
    lo = s;
  }
  return INFINITY;
}

double nearest_flat_angle(double theta) {
  return std::round(theta / (0.5 * kPi)) * 0.5 * kPi;
}

// ---- Walking -----------------------------------------------------------------

struct Step {
  double t_c = 0.0;      // heel strike
  double swing_s = 0.0;  // swing duration ending at t_c
  double x_start = 0.0;  // heel x when the swing starts
  double x_c = 0.0;      // heel x at the strike
  double v_down = 0.0;
  double v_fwd = 0.0;
};

class WalkModel : public TrajectoryModel {
 public:
  WalkModel(const WalkParams& p, ObjectSpec shoe) : p_(p), shoe_(std::move(shoe)) {}
  std::vector<Step> steps[2];
  double z_m[2] = {0.0, 0.0};

  Pose pose(double t_s, int body) const override {
    const std::vector<Step>& st = steps[body];
    const int dir = p_.direction;
    const double hx = shoe_.half_extents_m().x(), hy = shoe_.half_extents_m().y();
    double heel_x = 0.0, heel_h = 0.0, pitch = 0.0;  // pitch >= 0: toe up
    auto next = std::upper_bound(st.begin(), st.end(), t_s,
                                 [](double t, const Step& s) { return t < s.t_c; });
    if (next != st.end() && t_s >= next->t_c - next->swing_s) {
      const double T = next->swing_s;
      const double u = (t_s - (next->t_c - T)) / T;
      const double L = std::abs(next->x_c - next->x_start);
      const double beta = std::clamp(next->v_fwd * T / (2.0 * std::max(L, 1e-6)), 0.0, 0.5);
      const double a = next->v_down * T;
      const double lift = 0.8;  // 16 × 5 cm: extra clearance at mid swing
      heel_h = a * u * u * (1 - u) + lift * u * u * (1 - u) * (1 - u);
      heel_x = next->x_start + dir * L * ((1 - beta) * (3 * u * u - 2 * u * u * u) + beta * u * u);
      pitch = p_.strike_pitch_rad * smoothstep(u);
    } else if (next != st.begin()) {
      const Step& last = *(next - 1);
      const double s = t_s - last.t_c;
      const double tau = p_.heel_slide_s;
      const double sc = std::min(s, tau);
      heel_x = last.x_c + dir * (last.v_fwd * sc - last.v_fwd * sc * sc / (2.0 * tau));
      pitch = p_.strike_pitch_rad * (1.0 - smoothstep(s / p_.foot_flat_s));
    } else {
      heel_x = st.empty() ? p_.start_x_m : st.front().x_start;
    }
    const double theta = -dir * pitch;
    const double c = std::cos(theta), s = std::sin(theta);
    const double ax = -dir * hx, ay = hy;  // heel corner in the shoe frame
    const Eigen::Vector2d heel_rot(ax * c - ay * s, ax * s + ay * c);
    Pose pose;
    pose.roll_rad = theta;
    pose.position_m = {heel_x - heel_rot.x(), p_.ground_y_m - heel_h - heel_rot.y(), z_m[body]};
    pose.has_anchor = true;
    pose.anchor_m = {hip_x(t_s), p_.ground_y_m - p_.hip_height_m, z_m[body]};
    return pose;
  }

  double hip_x(double t_s) const {
    return p_.start_x_m + p_.direction * p_.stride_m / p_.cycle_s * t_s;
  }

 private:
  WalkParams p_;
  ObjectSpec shoe_;
};

// ---- Hammer ------------------------------------------------------------------

struct Strike {
  double t_c = 0.0;
  double omega_c = 0.0;  // handle angular speed at contact
  double down_s = 0.0;   // downswing duration
};

class HammerModel : public TrajectoryModel {
 public:
  HammerModel(const HammerParams& p, ObjectSpec head) : p_(p), head_(std::move(head)) {}
  std::vector<Strike> strikes;

  // Handle angle below horizontal (<= 0 while raised) at t.
  double angle(double t_s) const {
    const double up = p_.raise_angle_rad;
    auto next = std::upper_bound(strikes.begin(), strikes.end(), t_s,
                                 [](double t, const Strike& s) { return t < s.t_c; });
    if (next != strikes.end() && t_s >= next->t_c - next->down_s) {
      const double u = (t_s - (next->t_c - next->down_s)) / next->down_s;
      return -up + up * u * u;  // constant angular acceleration
    }
    if (next != strikes.begin()) {
      const Strike& last = *(next - 1);
      const double u = (t_s - last.t_c) / p_.lift_s;
      if (u < 1.0) {
        // Hermite from (0, rebound slope) to (-up, 0): never below the floor.
        const double m0 = -p_.rebound * last.omega_c * p_.lift_s;
        return (u * u * u - 2 * u * u + u) * m0 + (-2 * u * u * u + 3 * u * u) * (-up);
      }
    }
    return -up;
  }

  Pose pose(double t_s, int /*body*/) const override {
    const double phi = angle(t_s);
    const int dir = p_.direction;
    const Eigen::Vector3d pivot = this->pivot();
    Pose pose;
    pose.position_m = pivot + Eigen::Vector3d(dir * p_.handle_length_m * std::cos(phi),
                                              p_.handle_length_m * std::sin(phi), 0.0);
    pose.roll_rad = dir > 0 ? phi : kPi - phi;
    pose.has_anchor = true;
    pose.anchor_m = pivot;
    return pose;
  }

  Eigen::Vector3d pivot() const {
    return {p_.hand_x_m, p_.ground_y_m - head_.half_extents_m().y(), p_.depth_m};
  }

 private:
  HammerParams p_;
  ObjectSpec head_;
};

}  // namespace

double Pose::stretch() const {
  return 1.0 / std::sqrt(std::max(squash, 0.05));
}

std::string to_string(ContactKind kind) {
  switch (kind) {
    case ContactKind::kBounce:
      return "bounce";
    case ContactKind::kSettle:
      return "settle";
    case ContactKind::kHeelStrike:
      return "heel_strike";
    case ContactKind::kHammerStrike:
      return "hammer_strike";
  }
  return "unknown";
}

double lowest_point_offset_m(const ObjectSpec& spec, double roll_rad) {
  return lowest_point_local(spec, roll_rad).y();
}

Trajectory::Trajectory(MotionKind kind, std::vector<ObjectSpec> bodies, double ground_y_m,
                       std::shared_ptr<const TrajectoryModel> model, std::vector<Contact> contacts)
    : kind_(kind),
      bodies_(std::move(bodies)),
      ground_y_m_(ground_y_m),
      model_(std::move(model)),
      contacts_(std::move(contacts)) {
  std::sort(contacts_.begin(), contacts_.end(),
            [](const Contact& a, const Contact& b) { return a.t_s < b.t_s; });
}

Pose Trajectory::pose(double t_s, int body) const {
  if (body < 0 || body >= body_count())
    throw_internal_error("trajectory", "body index out of range");
  return model_->pose(t_s, body);
}

double Trajectory::clearance_m(double t_s, int body) const {
  const Pose p = pose(t_s, body);
  return ground_y_m_ -
         (p.position_m.y() + lowest_point_offset_m(bodies_.at(body), p.roll_rad) * p.squash);
}

Trajectory make_drop_trajectory(const ObjectSpec& spec, const DropParams& p, Rng& rng) {
  const std::string what = "drop of " + spec.name;
  require(p.drop_height_m >= 0.0, what, "drop_height_m", "must be >= 0");
  require(p.gravity_mps2 >= 0.0, what, "gravity_mps2", "must be >= 0");
  require(p.depth_m > 0.0, what, "depth_m", "must be > 0 (in front of the camera)");
  require(spec.restitution >= 0.0 && spec.restitution < 1.0, what, "restitution",
          "must be in [0, 1)");
  require(p.restitution_jitter >= 0.0 && p.restitution_jitter < 0.5, what, "restitution_jitter",
          "must be in [0, 0.5)");
  require(p.max_bounces >= 1, what, "max_bounces", "must be >= 1");
  require(p.settle_s > 0.0, what, "settle_s", "must be > 0");

  double omega = p.spin_radps;
  if (std::isnan(omega)) {
    omega = uniform(rng, spec.spin_min_radps, spec.spin_max_radps);
    if (uniform(rng, 0.0, 1.0) < 0.5) omega = -omega;
  }
  const double g = p.gravity_mps2;
  const double ground = p.ground_y_m;
  double theta = p.initial_roll_rad;
  Eigen::Vector3d pos(p.x_m, ground - p.drop_height_m - lowest_point_offset_m(spec, theta),
                      p.depth_m);
  Eigen::Vector3d vel(p.horizontal_speed_mps, 0.0, p.forward_speed_mps);
  auto model = std::make_shared<DropModel>(spec, ground, g, p.release_s, p.settle_s, pos, theta);
  std::vector<Contact> contacts;
  const bool is_sphere = spec.shape == Shape::kSphere;
  const double r = spec.radius_m();
  const double k = spec.inertia_ratio;
  const double rho = spec.shape == Shape::kSphere ? r : spec.half_extents_m().norm();
  double t = p.release_s;

  for (int bounce = 0;; ++bounce) {
    DropSegment flight;
    flight.kind = DropSegment::kFlight;
    flight.t0 = t;
    flight.p0 = pos;
    flight.v0 = vel;
    flight.theta0 = theta;
    flight.omega = omega;
    model->segments.push_back(flight);
    const FlightGap gap{spec, ground, pos.y(), vel.y(), theta, omega, g};
    const double s_c = first_touch(gap, p.end_s - t + 1.0);
    if (!std::isfinite(s_c) || t + s_c > p.end_s) break;

    // State at the first touch.
    t += s_c;
    pos += vel * s_c;
    pos.y() = ground - lowest_point_offset_m(spec, theta + omega * s_c);
    theta += omega * s_c;
    const double v_n = vel.y() + g * s_c;
    const double e = std::min(0.98, spec.restitution * uniform(rng, 1.0 - p.restitution_jitter,
                                                               1.0 + p.restitution_jitter));
    const double v_up = e * v_n;
    const bool last = v_up < p.min_bounce_speed_mps || bounce + 1 >= p.max_bounces;
    const double f_max = spec.friction * (1.0 + e) * v_n;  // Coulomb limit on tangential impulse

    Contact contact;
    contact.t_s = t;
    const Eigen::Vector2d low = lowest_point_local(spec, theta);
    contact.position_m = {pos.x() + low.x(), ground, pos.z()};
    contact.impact_speed_mps = v_n;
    contact.kind = last ? ContactKind::kSettle : ContactKind::kBounce;
    contact.restitution = last ? 0.0 : e;
    contact.duration_s = spec.soft ? spec.contact_duration_s : 0.0;
    contacts.push_back(contact);

    // Tangential response: friction drives a ball toward rolling; a box loses
    // speed and picks up a random change of spin from the corner it lands on.
    if (is_sphere) {
      const double slip = vel.x() - omega * r;
      double dvx = -slip * k / (1.0 + k);
      dvx = std::clamp(dvx, -f_max, f_max);
      vel.x() += dvx;
      omega -= dvx / (k * r);
      const double dvz = std::clamp(-vel.z() * k / (1.0 + k), -f_max, f_max);
      vel.z() += dvz;
    } else {
      const double dvx = std::clamp(-0.5 * vel.x(), -f_max, f_max);
      const double dvz = std::clamp(-0.5 * vel.z(), -f_max, f_max);
      vel.x() += dvx;
      vel.z() += dvz;
      omega = -0.35 * omega + uniform(rng, -0.5, 0.5) * spec.spin_max_radps;
      // A corner must not dig back into the floor right after lift-off.
      const double cap = 0.5 * v_up / rho;
      omega = std::clamp(omega, -cap, cap);
    }
    vel.y() = 0.0;

    if (spec.soft && spec.contact_duration_s > 0.0) {
      DropSegment squash;
      squash.kind = DropSegment::kContact;
      squash.t0 = t;
      squash.p0 = pos;
      squash.v0 = vel;
      squash.theta0 = theta;
      squash.omega = last ? 0.0 : omega;
      squash.duration_s = spec.contact_duration_s;
      squash.squash_depth = spec.squash_depth * std::min(1.0, v_n / 4.0);
      model->segments.push_back(squash);
      t += spec.contact_duration_s;
      pos += vel * spec.contact_duration_s;
      theta += squash.omega * spec.contact_duration_s;
      pos.y() = ground - lowest_point_offset_m(spec, theta);
    }

    if (last) {
      DropSegment rest;
      rest.kind = DropSegment::kRest;
      rest.t0 = t;
      rest.p0 = pos;
      rest.v0 = vel;
      rest.theta0 = theta;
      rest.theta_flat = nearest_flat_angle(theta);
      rest.decel_mps2 = (is_sphere ? spec.rolling_resistance : spec.friction) * std::max(g, 1e-9);
      rest.stop_s = vel.norm() / rest.decel_mps2;
      model->segments.push_back(rest);
      break;
    }
    vel.y() = -v_up;
  }
  return Trajectory(MotionKind::kFreeFall, {spec}, ground, model, std::move(contacts));
}

Trajectory make_walking_trajectory(const HumanMotionSpec& motion, const WalkParams& p, Rng& rng) {
  const std::string what = "walking";
  require(p.direction == 1 || p.direction == -1, what, "direction", "must be 1 or -1");
  require(p.cycle_s > 0.2, what, "cycle_s", "must be > 0.2 s");
  require(p.swing_fraction > 0.1 && p.swing_fraction < 0.6, what, "swing_fraction",
          "must be in (0.1, 0.6)");
  require(p.heel_speed_min_mps > 0.0 && p.heel_speed_max_mps >= p.heel_speed_min_mps, what,
          "heel_speed_min_mps", "need 0 < min <= max");
  require(p.heel_slide_s > 0.0 && p.foot_flat_s > 0.0, what, "heel_slide_s",
          "heel_slide_s and foot_flat_s must be > 0");
  require(p.depth_m > 0.0, what, "depth_m", "must be > 0");
  require(p.timing_jitter >= 0.0 && p.timing_jitter < 0.3, what, "timing_jitter",
          "must be in [0, 0.3)");

  auto model = std::make_shared<WalkModel>(p, motion.striker);
  std::vector<Contact> contacts;
  const double reach_m = 0.3;  // heel lands this far ahead of the hip
  for (int foot = 0; foot < 2; ++foot) {
    model->z_m[foot] = p.depth_m + (foot == 0 ? -0.5 : 0.5) * p.foot_separation_m;
    double t_c = p.first_strike_s + (foot == 0 ? 0.0 : 0.5 * p.cycle_s);
    double x_c = model->hip_x(t_c) + p.direction * reach_m;
    double x_start = x_c - p.direction * p.stride_m;
    while (t_c <= p.end_s) {
      const double cycle = p.cycle_s * uniform(rng, 1.0 - p.timing_jitter, 1.0 + p.timing_jitter);
      Step step;
      step.t_c = t_c;
      step.swing_s = p.swing_fraction * p.cycle_s;
      step.x_start = x_start;
      step.x_c = x_c;
      step.v_down = uniform(rng, p.heel_speed_min_mps, p.heel_speed_max_mps);
      step.v_fwd = p.heel_forward_speed_mps;
      model->steps[foot].push_back(step);

      Contact c;
      c.t_s = t_c;
      c.position_m = {x_c, p.ground_y_m, model->z_m[foot]};
      c.impact_speed_mps = step.v_down;
      c.kind = ContactKind::kHeelStrike;
      c.body = foot;
      c.duration_s = p.foot_flat_s;
      contacts.push_back(c);

      x_start = x_c + p.direction * 0.5 * step.v_fwd * p.heel_slide_s;
      x_c = x_start + p.direction * p.stride_m * cycle / p.cycle_s;
      t_c += cycle;
    }
  }
  Trajectory traj(MotionKind::kWalking, {motion.striker, motion.striker}, p.ground_y_m, model,
                  std::move(contacts));
  traj.set_limb(motion.limb);
  return traj;
}

Trajectory make_hammer_trajectory(const HumanMotionSpec& motion, const HammerParams& p, Rng& rng) {
  const std::string what = "hammer";
  require(p.direction == 1 || p.direction == -1, what, "direction", "must be 1 or -1");
  require(p.handle_length_m > motion.striker.size_m.x(), what, "handle_length_m",
          "must exceed the head's thickness");
  require(p.raise_angle_rad > 0.1 && p.raise_angle_rad < 1.5, what, "raise_angle_rad",
          "must be in (0.1, 1.5)");
  require(p.impact_speed_min_mps > 0.0 && p.impact_speed_max_mps >= p.impact_speed_min_mps, what,
          "impact_speed_min_mps", "need 0 < min <= max");
  require(p.rebound >= 0.0 && p.rebound < 1.0, what, "rebound", "must be in [0, 1)");
  require(p.lift_s > 0.0 && p.interval_s > 0.0, what, "interval_s",
          "interval_s and lift_s must be > 0");
  require(p.depth_m > 0.0, what, "depth_m", "must be > 0");

  auto model = std::make_shared<HammerModel>(p, motion.striker);
  std::vector<Contact> contacts;
  double t_c = p.first_strike_s;
  while (t_c <= p.end_s) {
    Strike s;
    const double v = uniform(rng, p.impact_speed_min_mps, p.impact_speed_max_mps);
    s.omega_c = v / p.handle_length_m;
    s.down_s = 2.0 * p.raise_angle_rad / s.omega_c;
    if (!model->strikes.empty()) {
      // The next downswing may only start once the head is back up.
      const double earliest = model->strikes.back().t_c + p.lift_s + s.down_s + 0.02;
      t_c = std::max(t_c, earliest);
      if (t_c > p.end_s) break;
    }
    s.t_c = t_c;
    model->strikes.push_back(s);
    Contact c;
    c.t_s = t_c;
    c.position_m = {p.hand_x_m + p.direction * p.handle_length_m, p.ground_y_m, p.depth_m};
    c.impact_speed_mps = v;
    c.kind = ContactKind::kHammerStrike;
    c.restitution = p.rebound;
    c.duration_s = 1e-3;
    contacts.push_back(c);
    t_c += p.interval_s * uniform(rng, 1.0 - p.interval_jitter, 1.0 + p.interval_jitter);
  }
  Trajectory traj(MotionKind::kHammer, {motion.striker}, p.ground_y_m, model, std::move(contacts));
  traj.set_limb(motion.limb);
  return traj;
}

}  // namespace fbd::sim
