#pragma once
// The depth task's network as one module: the depth regressor and, in the
// object-features variant, the encoder of the object's crop that feeds it.
// What the output means depends on the variant (DepthTarget): the trainer
// and evaluation turn it into metres with depth_from_output().
#include <torch/nn.h>

#include <string>
#include <vector>

#include "fbd/models/depth_regressor.h"
#include "fbd/models/object_encoder.h"

namespace fbd::train {

enum class DepthTarget {
  kDepth,    // with the highlight: metres
  kArrival,  // without it: the sound's arrival, as metres of travel from the window's start
  kOnset,    // indirect: the onset's time, as metres of travel from the window's start
};

struct DepthModelOptions {
  models::DepthRegressorOptions regressor;
  bool object_features = false;
  models::ObjectEncoderOptions object;
  DepthTarget target = DepthTarget::kDepth;
  int64_t lead_samples = 960;  // audio before the video contact time at no shift
  int64_t highlight_samples = 24;
  double audio_rate_hz = 48000;
  double speed_of_sound_mps = 343;
};

struct DepthModelImpl : torch::nn::Module {
  explicit DepthModelImpl(const DepthModelOptions& options);
  // input [B, channels, samples]; crop [B, 3, C, C] in [0, 1] with object features.
  torch::Tensor forward(const torch::Tensor& input, const torch::Tensor& crop = {});
  // The output → depth in metres; video_offset_m is the travel of sound over
  // the time from the window's start to the video contact.
  torch::Tensor depth_from_output(const torch::Tensor& output,
                                  const torch::Tensor& video_offset_m) const;
  const DepthModelOptions& options() const { return options_; }

 private:
  DepthModelOptions options_;
  models::DepthRegressor regressor_{nullptr};
  models::ObjectEncoder object_encoder_{nullptr};
};
TORCH_MODULE(DepthModel);

// The regressor's input from depth clips (audio [B, L], the row's video
// contact at sample video_sample[i]): a window of regressor.input_samples
// from lead_samples + shift[i] before the contact (zeros beyond the clip)
// and, with the highlight, a second channel that is 1 on highlight_samples
// around the contact. Training and inference both cut it here.
struct DepthInput {
  torch::Tensor input;           // [B, channels, input_samples]
  torch::Tensor video_offset_m;  // [B]: sound travel from the window's start to the contact
  std::vector<int64_t> starts;   // window starts in the clip's samples
};
DepthInput make_depth_input(const torch::Tensor& audio, const std::vector<int64_t>& video_sample,
                            const std::vector<int64_t>& shift, const DepthModelOptions& options);

std::string to_json(const DepthModelOptions& options);
DepthModelOptions depth_model_options_from_json(const std::string& json);
DepthTarget parse_depth_target(const std::string& name);  // depth, arrival, onset
// The study's names for what the regressor learned: direct (the highlight,
// metres out), no-highlight, indirect (onset labels); "+object" with the
// object's crop.
std::string variant_name(const DepthModelOptions& options);
std::string to_string(DepthTarget target);

}  // namespace fbd::train
