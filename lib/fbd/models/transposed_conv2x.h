#pragma once
// The transposed 4x4 convolution of stride 2 and padding 1 that doubles H and
// W (pix2pix's up block), computed as a sub-pixel convolution: each of the
// four output phases (even/odd row, even/odd column) sees at most 2x2 input
// pixels, so one 3x3 convolution with 4x the output channels followed by a
// pixel shuffle gives the same values. LibTorch 1.13's CPU kernel for
// transposed convolutions (im2col per sample, one thread) is 7-15x slower
// than its convolution on MAVNet's maps, where it was most of a training step.
//
// The parameters are those of torch::nn::ConvTranspose2d with the same
// options, with the same names, shapes and initialisation, so model files of
// either load into the other.
#include <torch/nn.h>

#include <cstdint>

namespace fbd::models {

struct TransposedConv2xImpl : torch::nn::Module {
  TransposedConv2xImpl(int64_t in_channels, int64_t out_channels, bool bias);
  // x [B, in, H, W] → [B, out, 2H, 2W], as ConvTranspose2d(in, out, 4, stride 2, padding 1).
  torch::Tensor forward(const torch::Tensor& x);

  torch::Tensor weight;  // [in, out, 4, 4], ConvTranspose2d's layout
  torch::Tensor bias;    // [out], or undefined
};
TORCH_MODULE(TransposedConv2x);

}  // namespace fbd::models
