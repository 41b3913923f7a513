#include "fbd/models/mavnet.h"

#include <string>
#include <vector>

#include "fbd/core/error.h"
#include "fbd/models/transposed_conv2x.h"

namespace fbd::models {

namespace nn = torch::nn;

namespace {

const char* const kWhat = "MAVNet options";

bool all_positive(const std::vector<int64_t>& sizes) {
  for (const int64_t n : sizes)
    if (n < 1) return false;
  return true;
}

// Strided 4x4 convolution: halves H and W.
nn::Sequential down_block(int64_t in, int64_t out) {
  return nn::Sequential(nn::Conv2d(nn::Conv2dOptions(in, out, 4).stride(2).padding(1).bias(false)),
                        nn::BatchNorm2d(out),
                        nn::LeakyReLU(nn::LeakyReLUOptions().negative_slope(0.2)));
}

// Transposed 4x4 convolution: doubles H and W. The outermost block outputs
// the mask logits, so it has neither a norm nor an activation.
nn::Sequential up_block(int64_t in, int64_t out, bool outermost) {
  nn::Sequential block(TransposedConv2x(in, out, /*bias=*/outermost));
  if (!outermost) {
    block->push_back(nn::BatchNorm2d(out));
    block->push_back(nn::ReLU());
  }
  return block;
}

}  // namespace

MavNetImpl::MavNetImpl(const MavNetOptions& options) : options_(options) {
  const size_t levels = options.down_channels.size();
  if (options.input_channels < 1) throw_input_error(kWhat, "must be at least 1", "input_channels");
  if (levels < 1) throw_input_error(kWhat, "needs at least one down block", "down_channels");
  if (!all_positive(options.down_channels) || !all_positive(options.up_channels) ||
      !all_positive(options.label_head_channels))
    throw_input_error(kWhat, "every channel count must be at least 1", "down_channels");
  if (options.up_channels.size() != levels)
    throw_input_error(kWhat, "needs as many up blocks as down blocks", "up_channels");
  if (options.up_channels.back() != 1)
    throw_input_error(kWhat, "the last up block is the one-channel mask", "up_channels");

  audio_encoder_ = register_module("audio_encoder", AudioEncoder(options.audio));

  int64_t in = options.input_channels;
  for (size_t i = 0; i < levels; ++i) {
    down_.push_back(
        register_module("down" + std::to_string(i + 1), down_block(in, options.down_channels[i])));
    in = options.down_channels[i];
  }
  // The deepest map joined with the tiled audio embedding.
  const int64_t joint = options.down_channels.back() + options.audio.embedding_dim;
  in = joint;
  for (size_t i = 0; i < levels; ++i) {
    const bool outermost = i + 1 == levels;
    up_.push_back(register_module("up" + std::to_string(i + 1),
                                  up_block(in, options.up_channels[i], outermost)));
    // Skip connection: concatenated with the down block of the same size.
    if (!outermost) in = options.up_channels[i] + options.down_channels[levels - 2 - i];
  }

  label_convs_ = register_module("label_convs", nn::Sequential());
  in = joint;
  for (const int64_t c : options.label_head_channels) {
    label_convs_->push_back(nn::Conv2d(nn::Conv2dOptions(in, c, 3).padding(1).bias(false)));
    label_convs_->push_back(nn::BatchNorm2d(c));
    label_convs_->push_back(nn::ReLU());
    in = c;
  }
  label_fc_ = register_module("label_fc", nn::Linear(in, 1));
}

MavNetOutput MavNetImpl::forward(const torch::Tensor& rgbf, const torch::Tensor& audio) {
  const int64_t multiple = size_multiple();
  if (rgbf.dim() != 4 || rgbf.size(1) != options_.input_channels || rgbf.size(2) % multiple != 0 ||
      rgbf.size(3) % multiple != 0)
    throw_internal_error("MAVNet",
                         "expects RGB-F of shape [B, " + std::to_string(options_.input_channels) +
                             ", H, W] with H and W multiples of " + std::to_string(multiple));
  if (audio.dim() != 2 || audio.size(0) != rgbf.size(0))
    throw_internal_error("MAVNet", "expects audio of shape [B, samples] for the B frames");

  std::vector<torch::Tensor> skips;
  torch::Tensor x = rgbf;
  for (auto& block : down_) {
    x = block->forward(x);
    skips.push_back(x);
  }
  // Replicate the embedding at every position of the deepest map.
  const torch::Tensor embedding = audio_encoder_->embed(audio);
  const torch::Tensor tiled = embedding.view({embedding.size(0), embedding.size(1), 1, 1})
                                  .expand({-1, -1, x.size(2), x.size(3)});
  const torch::Tensor joint = torch::cat({x, tiled}, 1);

  x = joint;
  for (size_t i = 0; i < up_.size(); ++i) {
    x = up_[i]->forward(x);
    if (i + 1 < up_.size()) x = torch::cat({x, skips[skips.size() - 2 - i]}, 1);
  }

  MavNetOutput out;
  out.mask_logits = x;
  const torch::Tensor label_map = label_convs_->is_empty() ? joint : label_convs_->forward(joint);
  out.label_logit = label_fc_(label_map.mean({2, 3})).squeeze(1);
  return out;
}

}  // namespace fbd::models
