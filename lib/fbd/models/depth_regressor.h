#pragma once
// The depth regressor: audio around the video contact time, with the contact
// time marked in a second "highlight" channel, straight to metres. It never
// names the audio event; it learns the delay between the highlight and the
// impact sound, which is the sound's time of flight.
//
//   [B, 2, samples] ──Conv1d (16-sample window, stride 8)──► [B, C, T]
//     ──as an image [B, 1, C, T]──► 2-D residual blocks ──► global mean
//     ──(concat object features)──► Linear ──► depth [B] in metres
#include <torch/nn.h>

#include <cstdint>
#include <vector>

#include "fbd/models/resnet.h"

namespace fbd::models {

struct DepthRegressorOptions {
  int64_t input_samples = 1600;  // 33 ms at 48 kHz: about 11 m of sound travel
  bool highlight = true;         // false: audio only, one input channel
  // The 1-D encoder: a window much shorter than an STFT's keeps the timing.
  int64_t encoder_channels = 64;
  int64_t encoder_window_samples = 16;
  int64_t encoder_stride_samples = 8;
  // Residual blocks after a 3x3 stem of residual_channels: each halves both
  // axes of the map, and every block after the first doubles the width, so
  // the receptive field spans the delays of the whole clip.
  int64_t residual_channels = 32;
  int64_t residual_blocks = 4;
  // The stem's stride on both axes: 2 makes the blocks four times cheaper
  // (for CPUs), at half the encoder's time resolution.
  int64_t stem_stride = 1;
  int64_t object_features = 0;  // > 0: an embedding joined before the last layer
  // How the map reaches the last layer. kMean: the global mean (the delay
  // must fit in the blocks' receptive field: a few hundred samples, about
  // 3 m, for the study's 1600-sample clips). kTime: the mean over the
  // embedding axis only, keeping time, so the last layer sees where the
  // sound is relative to the highlight however long the clip (a 0.25 s clip
  // holds delays up to 80 m).
  enum class Pooling { kMean, kTime };
  Pooling pooling = Pooling::kMean;
  // The last layer's output is scaled and shifted into the target's units, so
  // a fresh network starts near the training set's mean instead of at 0 m.
  double output_offset = 0;
  double output_scale = 1;
};

struct DepthRegressorImpl : torch::nn::Module {
  explicit DepthRegressorImpl(const DepthRegressorOptions& options = {});
  // input [B, input_channels(), input_samples]: channel 0 the audio, channel 1
  // (with highlight) 1 on the samples at the video contact time, else 0.
  // object_features [B, object_features] when the options ask for them.
  // Returns output_offset + output_scale · (last layer), [B]: the depth in
  // metres for the study's network.
  torch::Tensor forward(const torch::Tensor& input, const torch::Tensor& object_features = {});
  int64_t input_channels() const { return options_.highlight ? 2 : 1; }
  // Time steps T of the encoder's output for input_samples.
  int64_t encoder_steps() const;
  // Size of the map after the residual blocks along one axis of length n.
  int64_t after_blocks(int64_t n) const;
  const DepthRegressorOptions& options() const { return options_; }

 private:
  DepthRegressorOptions options_;
  torch::nn::Conv1d encoder_{nullptr};
  torch::nn::BatchNorm1d encoder_bn_{nullptr};
  torch::nn::Conv2d stem_{nullptr};
  torch::nn::BatchNorm2d stem_bn_{nullptr};
  torch::nn::Sequential residual_blocks_{nullptr};
  torch::nn::Linear head_{nullptr};
};
TORCH_MODULE(DepthRegressor);

}  // namespace fbd::models
