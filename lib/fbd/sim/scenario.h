#pragma once
// One clip's draw from the configuration: what collides, where, in which
// scene, heard how. Drawing is separate from rendering so the scenario mix can
// be tested (and reproduced from the seed) without producing any media.
#include <cstdint>
#include <string>
#include <vector>

#include "fbd/sim/catalog.h"
#include "fbd/sim/scene.h"
#include "fbd/sim/sim_config.h"
#include "fbd/sim/trajectory.h"

namespace fbd::sim {

// One colliding body (or a human motion) of a clip.
struct BodyPlan {
  MotionKind motion = MotionKind::kFreeFall;
  std::string object;  // catalog name, or the human motion's name ("walking", "hammer")
  DropParams drop;     // used for free fall
  WalkParams walk;     // used for walking
  HammerParams hammer; // used for hammer strikes
};


struct ClipPlan {
  int index = 0;
  std::string clip_id;
  Environment environment = Environment::kApartment;
  double target_distance_m = 10.0;  // drawn; the truth uses the real first contact
  double ground_y_m = 1.4;          // camera height above the floor
  double zoom = 1.0;
  double pitch_deg = 0.0;
  double duration_s = 0.7;
  // Capture, drawn from the clip's own kCapture stream (see SimulationConfig).
  double fps = 240.0;
  double readout_s = 0.004;  // rolling-shutter readout; 0: global shutter
  double exposure_s = 0.002;
  double shake_px = 0.0;  // handheld shake amplitude; 0: a still camera
  uint64_t shake_seed = 0;
  bool clutter = false;  // strongly textured, cluttered background
  uint64_t clutter_seed = 0;
  double temperature_c = 20.0;
  double av_offset_s = 0.001;  // audio later than video by this
  double snr_db = 30.0;
  std::vector<std::string> noise_types;  // ambient, wind, babble
  bool distractor_sound = false;
  bool recorded_sample = false;  // use the sample folder for the main impacts
  bool distractors = false;      // moving distractors allowed in the scene
  std::vector<BodyPlan> bodies;  // body 0 is the main one; more for multi-collision clips
};

// The clip's motion label as written to the manifest ("free_fall", "walking", "hammer").
std::string motion_label(const ClipPlan& plan);
// Object and material of the main body as written to the manifest.
std::string object_label(const ClipPlan& plan);
std::string material_label(const ClipPlan& plan);

// Deterministic per (config.seed, index).
ClipPlan plan_clip(const SimulationConfig& config, int index);

// The shutter speed a phone's auto exposure picks at `fps`: one of the usual
// steps (1/8000 s … 1/15 s) between `shortest_s` and half the frame period,
// one of the two longest indoors (dimmer), any outdoors; `u` in [0, 1) chooses.
double auto_exposure_s(double shortest_s, double fps, bool indoor, double u);

// Builds the trajectory of every body of the plan (bodies concatenated, their
// contacts merged and sorted, each contact's `body` set to its body index).
Trajectory build_trajectory(const ClipPlan& plan, uint64_t seed);

}  // namespace fbd::sim
