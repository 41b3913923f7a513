#pragma once
// Monodepth2's depth network (Godard et al., 2019), the study's monocular
// baseline: a ResNet-18 encoder and a decoder that upsamples back through the
// encoder's skip connections, predicting a sigmoid disparity at four scales.
//
//   image [B, 3, H, W] in [0, 1] ──(x − 0.45) / 0.225──► ResNet-18 stages
//     (1/2 … 1/32: 64, 64, 128, 256, 512 channels)
//   for i = 4 … 0: upconv_i_0 ──nearest ×2──► concat stage i−1 ──► upconv_i_1
//     ──(i < scales)──► dispconv_i ──sigmoid──► disparity at 1/2^i
//
// Every convolution of the decoder is a reflection-padded 3×3; the up-path
// ones are followed by an ELU, the disparity heads by a sigmoid. Parameter
// names follow this structure (encoder.layer2.0.conv1.weight,
// decoder.upconv_4_0.conv.weight, decoder.dispconv_0.conv.weight), and
// scripts/convert_monodepth2.py maps the official release's names onto them.
#include <torch/nn.h>

#include <cstdint>
#include <vector>

#include "fbd/models/resnet.h"

namespace fbd::models {

struct MonodepthOptions {
  int64_t encoder_base_width = 64;                                 // ResNet-18: 64
  std::vector<int64_t> decoder_channels = {16, 32, 64, 128, 256};  // at 1/1 … 1/16
  int64_t scales = 4;                                              // disparity outputs, 1/1 … 1/8
  // The sigmoid's [0, 1] spans disparities 1/max_depth_m … 1/min_depth_m.
  double min_depth_m = 0.1;
  double max_depth_m = 100;
};

// A reflection-padded 3×3 convolution, optionally followed by an ELU.
struct ReflectConvImpl : torch::nn::Module {
  ReflectConvImpl(int64_t in_channels, int64_t out_channels, bool elu);
  torch::Tensor forward(const torch::Tensor& x);

 private:
  torch::nn::Conv2d conv_{nullptr};
  bool elu_ = true;
};
TORCH_MODULE(ReflectConv);

struct MonodepthDecoderImpl : torch::nn::Module {
  MonodepthDecoderImpl(const std::vector<int64_t>& encoder_channels,
                       const MonodepthOptions& options);
  // The encoder's five maps → sigmoid disparities, scale 0 (full size) first.
  std::vector<torch::Tensor> forward(const std::vector<torch::Tensor>& stages);

 private:
  MonodepthOptions options_;
  std::vector<ReflectConv> upconv0_, upconv1_;  // index i: the block at 1/2^i
  std::vector<ReflectConv> dispconv_;           // index s: the head at 1/2^s
};
TORCH_MODULE(MonodepthDecoder);

struct MonodepthImpl : torch::nn::Module {
  explicit MonodepthImpl(const MonodepthOptions& options = {});
  // image [B, 3, H, W], RGB in [0, 1], H and W multiples of 32 (pad_to_32
  // makes them so) and at least 64. Returns the disparity per scale, [B, 1, H/2^s, W/2^s].
  std::vector<torch::Tensor> forward(const torch::Tensor& image);
  // A sigmoid disparity → depth in metres, between min_depth_m and max_depth_m.
  torch::Tensor depth_from_disparity(const torch::Tensor& disparity) const;
  // Depth in metres at the image's own size, for an image of any size: padded
  // to multiples of 32 by reflection at the bottom and right, run, cropped
  // back. Eval mode and no gradients are the caller's choice.
  torch::Tensor predict_depth(const torch::Tensor& image);
  const MonodepthOptions& options() const { return options_; }

 private:
  MonodepthOptions options_;
  ResNet18 encoder_{nullptr};
  MonodepthDecoder decoder_{nullptr};
};
TORCH_MODULE(Monodepth);

// The network needs sides divisible by 32 (five halvings). Pads [B, C, H, W]
// at the bottom and right, by reflection for images and with `value` when
// `reflect` is false (0 = no depth, for target maps).
torch::Tensor pad_to_32(const torch::Tensor& x, bool reflect, double value = 0);

}  // namespace fbd::models
