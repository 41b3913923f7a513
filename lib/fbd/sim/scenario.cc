#include "fbd/sim/scenario.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "fbd/core/error.h"
#include "fbd/core/math_constants.h"
#include "fbd/sim/camera_model.h"
#include "fbd/sim/rng.h"

namespace fbd::sim {
namespace {

bool chance(Rng& rng, double p) {
  return uniform(rng, 0.0, 1.0) < p;
}
template <typename T>
const T& pick(Rng& rng, const std::vector<T>& v) {
  return v[std::uniform_int_distribution<size_t>(0, v.size() - 1)(rng)];
}

std::vector<const ObjectSpec*> allowed_objects(const SimulationConfig& c) {
  std::vector<const ObjectSpec*> out;
  for (const ObjectSpec& s : object_catalog()) {
    const bool material_ok =
        c.materials.empty() || std::find(c.materials.begin(), c.materials.end(),
                                         to_string(s.material)) != c.materials.end();
    const bool object_ok = c.objects.empty() ||
                           std::find(c.objects.begin(), c.objects.end(), s.name) != c.objects.end();
    if (material_ok && object_ok) out.push_back(&s);
  }
  if (out.empty())
    throw_input_error("objects", "no object matches the chosen materials and objects");
  return out;
}

bool motion_allowed(const SimulationConfig& c, const std::string& m) {
  return c.motions.empty() || std::find(c.motions.begin(), c.motions.end(), m) != c.motions.end();
}

// Telescope magnification that keeps an object of `size_m` at `depth_m` at
// least min_object_px wide; a real rig has a few fixed settings, so round up
// to one of them.
double auto_zoom(const SimulationConfig& c, double size_m, double depth_m) {
  const double focal_px = 0.5 * c.width / std::tan(0.5 * c.hfov_deg * kPi / 180.0);
  const double px = focal_px * size_m / depth_m;
  const double needed = std::max(1.0, c.min_object_px / px);
  for (double z : {1.0, 2.0, 3.0, 5.0, 8.0, 10.0, 12.0, 16.0})
    if (z >= needed || z >= c.max_zoom) return std::min(z, c.max_zoom);
  return c.max_zoom;
}

// Visible half-extents (metres) at depth z for this zoom.
double half_width_m(const SimulationConfig& c, double zoom, double z) {
  return z * std::tan(0.5 * c.hfov_deg * kPi / 180.0) / zoom;
}
double half_height_m(const SimulationConfig& c, double zoom, double z) {
  return half_width_m(c, zoom, z) * c.height / c.width;
}

}  // namespace

std::string motion_label(const ClipPlan& plan) {
  return to_string(plan.bodies.at(0).motion);
}

std::string object_label(const ClipPlan& plan) {
  const BodyPlan& b = plan.bodies.at(0);
  if (b.motion == MotionKind::kFreeFall) return b.object;
  return find_human_motion(b.object).striker.name;
}

std::string material_label(const ClipPlan& plan) {
  const BodyPlan& b = plan.bodies.at(0);
  if (b.motion == MotionKind::kFreeFall) return to_string(find_object(b.object).material);
  return to_string(find_human_motion(b.object).striker.material);
}

ClipPlan plan_clip(const SimulationConfig& c, int index) {
  Rng rng = make_rng(c.seed, static_cast<uint64_t>(index), RngStream::kScenario);
  ClipPlan p;
  p.index = index;
  char id[32];
  std::snprintf(id, sizeof id, "clip%05d", index);
  p.clip_id = id;

  // Capture choices come from a stream of their own, drawn in a fixed order
  // whatever is switched on, so each option changes only its own clips.
  SeededDraw capture = make_draw(c.seed, static_cast<uint64_t>(index), RngStream::kCapture);
  const double u_rate = capture.unit();
  const double u_no_zoom = capture.unit();
  const double u_global_shutter = capture.unit();
  const double u_exposure = capture.unit();
  const double u_shake = capture.unit();
  const double u_shake_px = capture.unit();
  const uint64_t shake_seed = capture.next();
  const double u_clutter = capture.unit();
  const uint64_t clutter_seed = capture.next();
  const size_t n_rates = c.fps_mix.size();
  p.fps = n_rates == 0 ? c.fps
                       : c.fps_mix[std::min(n_rates - 1, static_cast<size_t>(u_rate * n_rates))];
  const bool no_zoom = u_no_zoom < c.no_zoom_share;
  p.readout_s = u_global_shutter < c.global_shutter_share ? 0.0 : c.readout_ms * 1e-3;
  if (u_shake < c.shake_share && c.shake_px > 0) {
    p.shake_px = c.shake_px * (0.5 + 0.5 * u_shake_px);
    p.shake_seed = shake_seed;
  }
  if (u_clutter < c.clutter_share) {
    p.clutter = true;
    p.clutter_seed = clutter_seed;
  }
  // A low rate needs a longer clip for min_frames_before_contact frames ahead
  // of the first contact (which falls at least 0.3 of the way in).
  const double duration_s = std::max(c.duration_s, c.min_frames_before_contact / p.fps / 0.3);

  std::vector<Environment> envs;
  for (const auto& e : c.environments) envs.push_back(parse_environment(e));
  if (envs.empty()) envs.assign(kAllEnvironments.begin(), kAllEnvironments.end());
  p.environment = pick(rng, envs);

  // Distances uniform in log space: the study's clips spread over 2–50 m with
  // many near ones; log-uniform keeps both ends populated.
  p.target_distance_m =
      std::exp(uniform(rng, std::log(c.distance_min_m), std::log(c.distance_max_m)));
  if (c.distance_min_m == c.distance_max_m) p.target_distance_m = c.distance_min_m;
  p.ground_y_m = uniform(rng, 1.2, 1.6);
  p.temperature_c = c.temperature_c + uniform(rng, -c.temperature_spread_c, c.temperature_spread_c);
  p.av_offset_s =
      1e-3 * std::normal_distribution<double>(c.av_offset_mean_ms, c.av_offset_std_ms)(rng);
  p.snr_db = uniform(rng, c.snr_db_min, c.snr_db_max);
  const bool indoor = is_indoor(p.environment);
  p.exposure_s = c.auto_exposure ? auto_exposure_s(c.exposure_ms * 1e-3, p.fps, indoor, u_exposure)
                                 : c.exposure_ms * 1e-3;
  p.noise_types = {"ambient"};
  if (!indoor && chance(rng, 0.4)) p.noise_types.push_back("wind");
  if (chance(rng, 0.25)) p.noise_types.push_back("babble");
  p.distractor_sound = chance(rng, c.distractor_sound_share);
  p.recorded_sample = !c.sample_folder.empty() && chance(rng, c.sample_share);
  p.distractors = c.distractors && chance(rng, c.distractor_share);

  // Main motion.
  const bool walk_ok = motion_allowed(c, "walking"), hammer_ok = motion_allowed(c, "hammer");
  const bool fall_ok = motion_allowed(c, "free_fall");
  BodyPlan main;
  if ((walk_ok || hammer_ok) && (!fall_ok || chance(rng, c.human_motion_share))) {
    main.motion =
        (walk_ok && (!hammer_ok || chance(rng, 0.5))) ? MotionKind::kWalking : MotionKind::kHammer;
    main.object = main.motion == MotionKind::kWalking ? "walking" : "hammer";
  } else {
    main.motion = MotionKind::kFreeFall;
    main.object = pick(rng, allowed_objects(c))->name;
  }

  const double size_m = main.motion == MotionKind::kFreeFall
                            ? find_object(main.object).size_m.maxCoeff()
                            : find_human_motion(main.object).striker.size_m.maxCoeff();
  if (no_zoom && c.no_zoom_min_object_px > 0 && c.distance_max_m > c.distance_min_m) {
    // Without a telescope the object must stay near enough to be seen: the
    // same log-uniform draw, mapped onto the distances where it is at least
    // no_zoom_min_object_px wide (never nearer than distance_min_m).
    const double focal_px = 0.5 * c.width / std::tan(0.5 * c.hfov_deg * kPi / 180.0);
    const double far_m = std::hypot(focal_px * size_m / c.no_zoom_min_object_px, p.ground_y_m);
    const double hi = std::clamp(far_m, c.distance_min_m, c.distance_max_m);
    const double lo_log = std::log(c.distance_min_m);
    const double frac =
        (std::log(p.target_distance_m) - lo_log) / (std::log(c.distance_max_m) - lo_log);
    p.target_distance_m = std::exp(lo_log + frac * (std::log(hi) - lo_log));
  }
  // Depth along the optical axis that puts the contact point at the target distance.
  const double lateral_guess = 0.0;
  const double z = std::sqrt(std::max(0.25, p.target_distance_m * p.target_distance_m -
                                                p.ground_y_m * p.ground_y_m - lateral_guess));
  p.zoom = no_zoom ? 1.0 : c.zoom > 0 ? c.zoom : auto_zoom(c, size_m, z);
  CameraOptions cam;
  cam.width_px = c.width;
  cam.height_px = c.height;
  cam.hfov_deg = c.hfov_deg;
  cam.zoom = p.zoom;
  const double row_fraction = uniform(rng, 0.6, 0.75);
  p.pitch_deg = aim_pitch_deg(cam, p.ground_y_m, z, row_fraction);
  const double half_w = half_width_m(c, p.zoom, z);
  // Room above the contact point that stays in view.
  const double room_above_m = 2 * half_height_m(c, p.zoom, z) * row_fraction;

  const double first_contact_s = uniform(rng, 0.3, 0.45) * duration_s + 0.05;
  auto plan_drop = [&](const std::string& object, double x_m, double contact_s, double depth_m) {
    BodyPlan b;
    b.motion = MotionKind::kFreeFall;
    b.object = object;
    DropParams& d = b.drop;
    d.ground_y_m = p.ground_y_m;
    d.depth_m = depth_m;
    d.x_m = x_m;
    d.drop_height_m = std::clamp(uniform(rng, 0.3, 1.2), 0.1, std::max(0.15, 0.8 * room_above_m));
    const double fall_s = std::sqrt(2.0 * d.drop_height_m / d.gravity_mps2);
    // A long drop may have started before the recording: the object is then
    // already falling in the first frame, as when a phone starts late.
    d.release_s = contact_s - fall_s;
    d.horizontal_speed_mps = uniform(rng, -0.3, 0.3) * std::min(1.0, half_w);
    d.forward_speed_mps = uniform(rng, -0.1, 0.1);
    d.initial_roll_rad = uniform(rng, -kPi, kPi);
    d.end_s = duration_s + 1.0;
    return b;
  };
  if (main.motion == MotionKind::kFreeFall) {
    main = plan_drop(main.object, uniform(rng, -0.3, 0.3) * half_w, first_contact_s, z);
  } else if (main.motion == MotionKind::kWalking) {
    WalkParams& w = main.walk;
    w.ground_y_m = p.ground_y_m;
    w.depth_m = z;
    w.direction = chance(rng, 0.5) ? 1 : -1;
    w.start_x_m = -w.direction * 0.5 * half_w;
    w.first_strike_s = first_contact_s;
    w.cycle_s = uniform(rng, 0.95, 1.25);
    w.end_s = duration_s + 1.0;
  } else {
    HammerParams& h = main.hammer;
    h.ground_y_m = p.ground_y_m;
    h.depth_m = z;
    h.hand_x_m = uniform(rng, -0.3, 0.3) * half_w;
    h.direction = chance(rng, 0.5) ? 1 : -1;
    h.first_strike_s = first_contact_s;
    h.interval_s = uniform(rng, 0.45, 0.8);
    h.end_s = duration_s + 1.0;
  }
  p.bodies.push_back(main);

  // Multi-collision clips: one or two more falling objects, different-looking
  // or similar-looking (same material), sometimes overlapping in time.
  if (chance(rng, c.multi_collision_share)) {
    const int extra = chance(rng, 0.6) ? 1 : 2;
    const auto objects = allowed_objects(c);
    for (int k = 0; k < extra; ++k) {
      std::string object = pick(rng, objects)->name;
      if (main.motion == MotionKind::kFreeFall && chance(rng, 0.4)) {
        // Similar-looking: same material as the main object when possible.
        const auto same = objects_of(find_object(main.object).material);
        if (!same.empty()) object = pick(rng, same)->name;
      }
      const double dt = chance(rng, 0.25) ? uniform(rng, -0.004, 0.004) : uniform(rng, 0.03, 0.25);
      const double x = (k % 2 == 0 ? 1 : -1) * uniform(rng, 0.35, 0.75) * half_w;
      p.bodies.push_back(plan_drop(object, x, first_contact_s + dt, z * uniform(rng, 0.97, 1.03)));
    }
  }

  // Long enough for every arrival of the first contacts plus an impact clip after it.
  const double max_delay_s = c.distance_max_m * 1.05 / 331.0 + 0.01;
  p.duration_s = std::max(duration_s, first_contact_s + max_delay_s + 0.15);
  // ... and as many frames after it.
  p.duration_s =
      std::max(p.duration_s, first_contact_s + (c.min_frames_before_contact + 1) / p.fps);
  return p;
}

double auto_exposure_s(double shortest_s, double fps, bool indoor, double u) {
  static constexpr double kSteps[] = {1.0 / 8000, 1.0 / 4000, 1.0 / 2000, 1.0 / 1000, 1.0 / 500,
                                      1.0 / 250,  1.0 / 120,  1.0 / 60,   1.0 / 30,   1.0 / 15};
  const double longest = 0.5 / fps;
  const double lo = std::min(shortest_s, longest);
  std::vector<double> fit;
  for (double s : kSteps)
    if (s >= lo * (1 - 1e-9) && s <= longest * (1 + 1e-9)) fit.push_back(s);
  if (fit.empty()) return lo;
  const size_t first = indoor && fit.size() > 2 ? fit.size() - 2 : 0;
  const size_t n = fit.size() - first;
  return fit[first + std::min(n - 1, static_cast<size_t>(u * n))];
}

namespace {

// Concatenation of several single-motion trajectories.
class CompositeModel : public TrajectoryModel {
 public:
  explicit CompositeModel(std::vector<std::pair<Trajectory, int>> parts)
      : parts_(std::move(parts)) {}
  Pose pose(double t_s, int body) const override {
    const auto& [traj, local] = parts_.at(static_cast<size_t>(body));
    return traj.pose(t_s, local);
  }

 private:
  std::vector<std::pair<Trajectory, int>> parts_;  // (trajectory, body index within it)
};

}  // namespace

Trajectory build_trajectory(const ClipPlan& plan, uint64_t seed) {
  std::vector<Trajectory> parts;
  Rng rng = make_rng(seed, static_cast<uint64_t>(plan.index), RngStream::kPhysics);
  for (const BodyPlan& b : plan.bodies) {
    switch (b.motion) {
      case MotionKind::kFreeFall:
        parts.push_back(make_drop_trajectory(find_object(b.object), b.drop, rng));
        break;
      case MotionKind::kWalking:
        parts.push_back(make_walking_trajectory(find_human_motion(b.object), b.walk, rng));
        break;
      case MotionKind::kHammer:
        parts.push_back(make_hammer_trajectory(find_human_motion(b.object), b.hammer, rng));
        break;
    }
  }
  if (parts.size() == 1) return parts.front();
  std::vector<ObjectSpec> bodies;
  std::vector<std::pair<Trajectory, int>> index;
  std::vector<Contact> contacts;
  for (const Trajectory& t : parts) {
    const int offset = static_cast<int>(bodies.size());
    for (int b = 0; b < t.body_count(); ++b) {
      bodies.push_back(t.body(b));
      index.emplace_back(t, b);
    }
    for (Contact c : t.contacts()) {
      c.body += offset;
      contacts.push_back(c);
    }
  }
  std::sort(contacts.begin(), contacts.end(),
            [](const Contact& a, const Contact& b) { return a.t_s < b.t_s; });
  Trajectory out(parts.front().kind(), bodies, parts.front().ground_y_m(),
                 std::make_shared<CompositeModel>(std::move(index)), contacts);
  out.set_limb(parts.front().limb());
  return out;
}

}  // namespace fbd::sim
