#pragma once
// The methods an evaluation can run, by the names experiment files use.
#include <optional>
#include <string>
#include <vector>

#include "fbd/infer/pipeline.h"

namespace fbd::eval {

enum class Method {
  kFbdepth,                // the study's: MAVNet masks, video timing, the depth regressor
  kFbdepthAutomaticMasks,  // the same with the labels-free masks instead of MAVNet's
  kPhysics,                // no depth model: speed of sound × (onset − contact − offset)
  kOracle,                 // true contact and arrival times, only the offset estimated
  kIndirect,               // automatic masks, the regressor trained on onset labels
  kNoHighlight,            // automatic masks, the regressor without the highlight channel
  kMonodepth,              // the monocular baseline: Monodepth2's depth at the object
  kMonocular,              // any TorchScript depth network (--baseline-model), the same way
};

// A design choice of the video contact timing that a method makes instead
// of the store's own (docs/evaluation.md): what is tracked, the fit on each
// side, the flow, whether the rig's rolling shutter is corrected.
struct TimingChoice {
  std::optional<vision::TrackSource> track;
  std::optional<vision::FitModel> fit;
  std::optional<vision::FlowBackend> flow;
  bool rolling_shutter = true;  // false: the rig's readout taken as zero
  bool is_default() const { return !track && !fit && !flow && rolling_shutter; }
  // Makes the choice in options the pipeline was given the store's in.
  void apply(infer::PipelineOptions& options) const;
};

struct MethodInfo {
  Method method;
  const char* name;
  const char* description;
  bool needs_mavnet;
  const char* depth_variant;  // the depth model it reads (train::variant_name); "" for none
  infer::MaskMethod masks;    // which pipeline run it reads (not for the oracle)
  // A monocular network on the collision frame: no pipeline run, no audio.
  bool monocular = false;
  TimingChoice timing = {};  // the store's unless the method is a design choice
  // The generator's truth masks (clip::TruthMasks) instead of `masks`.
  bool truth_masks = false;
};

// The pipeline run a method reads: methods with the same masks and timing
// choice share one.
std::string run_name(const MethodInfo& method);

const std::vector<MethodInfo>& all_methods();
std::vector<std::string> method_names();
const MethodInfo& method_info(const std::string& name);  // throws fbd::Error (input)

}  // namespace fbd::eval
