#include "fbd/eval/methods.h"

#include "fbd/core/error.h"

namespace fbd::eval {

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
  };
  return m;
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
