#pragma once
// MAVNet, the motion-aware audio-visual correspondence network: does this
// frame belong to the impact sound, and which of its pixels made it?
//
//   RGB-F crop ──down×5──► deepest map ─┐
//                                       ├─ concat ──up×5 (+ skips)──► mask logits
//   audio ──AudioEncoder──► embedding ──┘ (tiled)   └──label head──► label logit
//
// The U-Net follows pix2pix / Sound of Pixels: each down block halves the
// resolution with a strided 4x4 convolution, each up block doubles it with a
// transposed one and is concatenated with the down block of its size. Crops
// must therefore be a multiple of 2^5 = 32 pixels on each side (96, 128, ...).
#include <torch/nn.h>

#include <cstdint>
#include <vector>

#include "fbd/models/audio_encoder.h"

namespace fbd::models {

struct MavNetOptions {
  int64_t input_channels = 5;  // RGB + the flow (dx, dy) to the previous frame
  std::vector<int64_t> down_channels{16, 32, 64, 128, 256};
  std::vector<int64_t> up_channels{256, 128, 64, 32,
                                   1};                // one per down block; the last is the mask
  std::vector<int64_t> label_head_channels{128, 64};  // 3x3 convolutions before the linear layer
  AudioEncoderOptions audio;
};

struct MavNetOutput {
  torch::Tensor mask_logits;  // [B, 1, H, W], for BCE with logits
  torch::Tensor label_logit;  // [B]: logit that the frame belongs to the impact sound
};

struct MavNetImpl : torch::nn::Module {
  explicit MavNetImpl(const MavNetOptions& options = {});
  // rgbf [B, input_channels, H, W] with H, W multiples of size_multiple();
  // audio [B, samples], the clip paired with the frame.
  MavNetOutput forward(const torch::Tensor& rgbf, const torch::Tensor& audio);
  // The encoder inside, e.g. to load pretrained classifier weights into it.
  AudioEncoder& audio_encoder() { return audio_encoder_; }
  int64_t size_multiple() const { return int64_t{1} << options_.down_channels.size(); }
  const MavNetOptions& options() const { return options_; }

 private:
  MavNetOptions options_;
  AudioEncoder audio_encoder_{nullptr};
  std::vector<torch::nn::Sequential> down_;  // full resolution -> 1/32
  std::vector<torch::nn::Sequential> up_;    // 1/32 -> full resolution
  torch::nn::Sequential label_convs_{nullptr};
  torch::nn::Linear label_fc_{nullptr};
};
TORCH_MODULE(MavNet);

}  // namespace fbd::models
