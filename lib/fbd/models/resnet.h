#pragma once
// ResNet-18 (He et al., 2016) as a feature trunk, without its classifier. The
// audio encoder runs it on a one-channel log-mel image; a Monodepth2 encoder
// can reuse its per-stage maps.
#include <torch/nn.h>

#include <cstdint>
#include <vector>

namespace fbd::models {

// Two 3x3 convolutions and a shortcut; the shortcut is a strided 1x1
// projection when the block changes the resolution or the width.
struct BasicBlockImpl : torch::nn::Module {
  BasicBlockImpl(int64_t in_channels, int64_t out_channels, int64_t stride = 1);
  torch::Tensor forward(const torch::Tensor& x);

 private:
  torch::nn::Conv2d conv1_{nullptr};
  torch::nn::BatchNorm2d bn1_{nullptr};
  torch::nn::Conv2d conv2_{nullptr};
  torch::nn::BatchNorm2d bn2_{nullptr};
  torch::nn::Sequential projection_{nullptr};  // empty: identity shortcut
};
TORCH_MODULE(BasicBlock);

struct ResNetOptions {
  int64_t input_channels = 3;
  // Width of the stem and the first stage; the stages are base, base, 2 base,
  // 4 base, 8 base wide (64, 64, 128, 256, 512 for ResNet-18).
  int64_t base_width = 64;
};

struct ResNetFeatures {
  torch::Tensor pooled;  // [B, 8 base]: global average of the last stage
  // The stem (1/2 resolution, after its ReLU, before the max pool) and the
  // four stages (1/4 ... 1/32), as Monodepth2's encoder exposes them.
  std::vector<torch::Tensor> stages;
};

struct ResNet18Impl : torch::nn::Module {
  explicit ResNet18Impl(const ResNetOptions& options = {});
  // [B, input_channels, H, W] -> [B, feature_channels()].
  torch::Tensor forward(const torch::Tensor& x);
  // The pooled features and the five maps of ResNetFeatures::stages.
  ResNetFeatures features(const torch::Tensor& x);
  int64_t feature_channels() const { return 8 * options_.base_width; }
  // Channels of each map in ResNetFeatures::stages.
  std::vector<int64_t> stage_channels() const;
  const ResNetOptions& options() const { return options_; }

 private:
  ResNetOptions options_;
  torch::nn::Conv2d stem_conv_{nullptr};
  torch::nn::BatchNorm2d stem_bn_{nullptr};
  torch::nn::MaxPool2d stem_pool_{nullptr};
  std::vector<torch::nn::Sequential> layers_;  // layer1 ... layer4, two blocks each
};
TORCH_MODULE(ResNet18);

}  // namespace fbd::models
