#pragma once
// A small encoder of the colliding object's crop at the contact frame, for the
// depth regressor's object-features variant (the later version of the study:
// how an object sounds depends on what it is, so its look helps place the
// onset). Strided 3x3 convolutions, a global mean, a linear projection.
#include <torch/nn.h>

#include <cstdint>
#include <vector>

namespace fbd::models {

struct ObjectEncoderOptions {
  int64_t input_channels = 3;                     // RGB in [0, 1]
  std::vector<int64_t> channels{16, 32, 64, 64};  // each block halves the resolution
  int64_t features = 32;                          // output size
};

struct ObjectEncoderImpl : torch::nn::Module {
  explicit ObjectEncoderImpl(const ObjectEncoderOptions& options = {});
  // [B, input_channels, H, W] -> [B, features].
  torch::Tensor forward(const torch::Tensor& crop);
  const ObjectEncoderOptions& options() const { return options_; }

 private:
  ObjectEncoderOptions options_;
  torch::nn::Sequential blocks_{nullptr};
  torch::nn::Linear projection_{nullptr};
};
TORCH_MODULE(ObjectEncoder);

}  // namespace fbd::models
