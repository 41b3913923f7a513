#include "fbd/models/depth_regressor.h"

#include <string>

#include "fbd/core/error.h"

namespace fbd::models {

namespace nn = torch::nn;

DepthRegressorImpl::DepthRegressorImpl(const DepthRegressorOptions& options) : options_(options) {
  const char* what = "depth regressor options";
  if (options.encoder_window_samples < 1 || options.encoder_stride_samples < 1)
    throw_input_error(what, "the encoder's window and stride must be at least 1",
                      "encoder_window_samples");
  if (options.input_samples < options.encoder_window_samples)
    throw_input_error(what, "must be at least the encoder window", "input_samples");
  if (options.encoder_channels < 1)
    throw_input_error(what, "must be at least 1", "encoder_channels");
  if (options.residual_channels < 1)
    throw_input_error(what, "must be at least 1", "residual_channels");
  if (options.residual_blocks < 0)
    throw_input_error(what, "must not be negative", "residual_blocks");
  if (options.object_features < 0)
    throw_input_error(what, "must not be negative", "object_features");
  if (options.stem_stride < 1) throw_input_error(what, "must be at least 1", "stem_stride");
  if (!(options.output_scale > 0)) throw_input_error(what, "must be positive", "output_scale");

  encoder_ = register_module(
      "encoder", nn::Conv1d(nn::Conv1dOptions(input_channels(), options.encoder_channels,
                                              options.encoder_window_samples)
                                .stride(options.encoder_stride_samples)
                                .bias(false)));
  encoder_bn_ = register_module("encoder_bn", nn::BatchNorm1d(options.encoder_channels));
  stem_ = register_module("stem", nn::Conv2d(nn::Conv2dOptions(1, options.residual_channels, 3)
                                                 .stride(options.stem_stride)
                                                 .padding(1)
                                                 .bias(false)));
  stem_bn_ = register_module("stem_bn", nn::BatchNorm2d(options.residual_channels));
  residual_blocks_ = register_module("residual_blocks", nn::Sequential());
  int64_t width = options.residual_channels;
  for (int64_t i = 0; i < options.residual_blocks; ++i) {
    const int64_t out = i == 0 ? width : 2 * width;
    residual_blocks_->push_back(BasicBlock(width, out, /*stride=*/2));
    width = out;
  }
  const int64_t pooled = options.pooling == DepthRegressorOptions::Pooling::kTime
                             ? width * after_blocks(encoder_steps())
                             : width;
  head_ = register_module("head", nn::Linear(pooled + options.object_features, 1));
}

int64_t DepthRegressorImpl::encoder_steps() const {
  return (options_.input_samples - options_.encoder_window_samples) /
             options_.encoder_stride_samples +
         1;
}

int64_t DepthRegressorImpl::after_blocks(int64_t n) const {
  // The stem and each block's first 3x3 convolution (padding 1) stride it.
  n = (n - 1) / options_.stem_stride + 1;
  for (int64_t i = 0; i < options_.residual_blocks; ++i) n = (n - 1) / 2 + 1;
  return n;
}

torch::Tensor DepthRegressorImpl::forward(const torch::Tensor& input,
                                          const torch::Tensor& object_features) {
  if (input.dim() != 3 || input.size(1) != input_channels() ||
      input.size(2) != options_.input_samples)
    throw_internal_error("depth regressor", "expects input of shape [B, " +
                                                std::to_string(input_channels()) + ", " +
                                                std::to_string(options_.input_samples) + "]");
  const bool joins_objects = options_.object_features > 0;
  if (joins_objects != object_features.defined())
    throw_internal_error("depth regressor",
                         joins_objects ? "the options ask for object features"
                                       : "object features given but the options have none");
  if (joins_objects && (object_features.dim() != 2 || object_features.size(0) != input.size(0) ||
                        object_features.size(1) != options_.object_features))
    throw_internal_error("depth regressor", "expects object features of shape [B, " +
                                                std::to_string(options_.object_features) + "]");

  torch::Tensor x = torch::relu(encoder_bn_(encoder_(input)));  // [B, C, T]
  // The embeddings as a one-channel image: the residual blocks look for the
  // delay pattern across time and embedding dimensions together.
  x = torch::relu(stem_bn_(stem_(x.unsqueeze(1))));  // [B, residual_channels, C, T]
  if (!residual_blocks_->is_empty()) x = residual_blocks_->forward(x);
  x = options_.pooling == DepthRegressorOptions::Pooling::kTime ? x.mean(2).flatten(1)
                                                                : x.mean({2, 3});
  if (joins_objects) x = torch::cat({x, object_features}, 1);
  return head_(x).squeeze(1) * options_.output_scale + options_.output_offset;
}

}  // namespace fbd::models
