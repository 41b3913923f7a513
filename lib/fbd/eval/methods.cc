#include "fbd/eval/methods.h"

#include "fbd/core/error.h"

namespace fbd::eval {

namespace {

MethodInfo physics_with(const char* name, const char* description, TimingChoice timing) {
  MethodInfo m{
      Method::kPhysics, name, description, false, "", infer::MaskMethod::kAutomatic, false};
  m.timing = timing;
  return m;
}

MethodInfo truth_masked(MethodInfo m) {
  m.truth_masks = true;
  return m;
}

}  // namespace

const std::vector<MethodInfo>& all_methods() {
  static const std::vector<MethodInfo> m = {
      {Method::kFbdepth, "fbdepth",
       "MAVNet's masks, video contact timing, the depth regressor (the study's pipeline)", true,
       "direct", infer::MaskMethod::kMavnet},
      {Method::kFbdepthAutomaticMasks, "fbdepth-automatic-masks",
       "the labels-free masks instead of MAVNet's, then the same timing and regressor", false,
       "direct", infer::MaskMethod::kAutomatic},
      {Method::kPhysics, "physics",
       "no depth model: speed of sound x (impact onset - video contact - offset calibrated on the "
       "training split)",
       false, "", infer::MaskMethod::kAutomatic},
      {Method::kOracle, "oracle",
       "true contact and sound arrival times (simulated data), only the offset estimated: the "
       "floor of any timing-based estimator",
       false, "", infer::MaskMethod::kAutomatic},
      {Method::kIndirect, "indirect-automatic-masks",
       "the labels-free masks, the regressor trained on the onset's time (fbd-train depth "
       "--target indirect): the study's indirect audio learning",
       false, "indirect", infer::MaskMethod::kAutomatic},
      {Method::kNoHighlight, "no-highlight-automatic-masks",
       "the labels-free masks, the regressor without the highlight channel (fbd-train depth "
       "--highlight=false)",
       false, "no-highlight", infer::MaskMethod::kAutomatic},
      {Method::kMonodepth, "monodepth2",
       "the monocular baseline: Monodepth2 fine-tuned on the LiDAR depth maps (fbd-train "
       "monodepth), its median depth inside the object's mask at the collision frame as a range "
       "from the camera",
       false, "", infer::MaskMethod::kAutomatic, true},
      {Method::kMonocular, "monocular",
       "any monocular depth network exported to TorchScript (--baseline-model), read like "
       "monodepth2; relative and inverse outputs are aligned per frame to the LiDAR map (an "
       "oracle the table names)",
       false, "", infer::MaskMethod::kAutomatic, true},
      // Design choices of the video timing, each on the physics delay (no
      // model between the timing and the depth).
      physics_with("physics-study-timing",
                   "physics with the study's video timing: the object's pixels followed by flow, "
                   "a line fitted on each side",
                   {vision::TrackSource::kFlow, vision::FitModel::kLinear, {}, true}),
      physics_with("physics-centroid-track",
                   "physics with the mask's centroid tracked (no flow) and the automatic fit",
                   {vision::TrackSource::kCentroid, {}, {}, true}),
      physics_with("physics-linear-fit", "physics with a line fitted on each side of the contact",
                   {{}, vision::FitModel::kLinear, {}, true}),
      physics_with("physics-quadratic-fit",
                   "physics with a parabola fitted on each side (no shared acceleration)",
                   {{}, vision::FitModel::kQuadratic, {}, true}),
      physics_with("physics-farneback-flow",
                   "physics with the pixels followed by Farneback's flow instead of DIS",
                   {vision::TrackSource::kFlow, {}, vision::FlowBackend::kFarneback, true}),
      physics_with("physics-no-rolling-shutter",
                   "physics with the rig's rolling-shutter readout ignored (taken as zero)",
                   {{}, {}, {}, false}),
      truth_masked(physics_with("physics-truth-masks",
                                "physics behind the generator's truth masks of the body that "
                                "sounded (simulated data): the timing's error without the masks'",
                                {})),
  };
  return m;
}

void TimingChoice::apply(infer::PipelineOptions& o) const {
  vision::FineOptions& fine = o.chain.timing.events.fine;
  if (track) fine.track = *track;
  if (fit) fine.fit = *fit;
  if (flow) o.chain.timing.events.flow.backend = *flow;
  if (!rolling_shutter) fine.readout_s = 0;
}

std::string run_name(const MethodInfo& m) {
  std::string name = m.truth_masks ? "truth" : infer::to_string(m.masks);
  if (m.timing.is_default()) return name;
  const TimingChoice& t = m.timing;
  if (t.track) name += "/track=" + vision::to_string(*t.track);
  if (t.fit) name += "/fit=" + vision::to_string(*t.fit);
  if (t.flow) name += "/flow=" + vision::to_string(*t.flow);
  if (!t.rolling_shutter) name += "/no-rolling-shutter";
  return name;
}

std::vector<std::string> method_names() {
  std::vector<std::string> names;
  for (const MethodInfo& m : all_methods()) names.push_back(m.name);
  return names;
}

const MethodInfo& method_info(const std::string& name) {
  for (const MethodInfo& m : all_methods())
    if (name == m.name) return m;
  std::string valid;
  for (const MethodInfo& m : all_methods())
    valid += (valid.empty() ? "" : ", ") + std::string(m.name);
  throw_input_error("method", "'" + name + "' is not one of " + valid);
}

}  // namespace fbd::eval
