#include "fbd/models/object_encoder.h"

#include "fbd/core/error.h"

namespace fbd::models {

namespace nn = torch::nn;

ObjectEncoderImpl::ObjectEncoderImpl(const ObjectEncoderOptions& options) : options_(options) {
  if (options.channels.empty())
    throw_input_error("object encoder options", "needs at least one block", "channels");
  if (options.features < 1)
    throw_input_error("object encoder options", "must be at least 1", "features");
  blocks_ = register_module("blocks", nn::Sequential());
  int64_t in = options.input_channels;
  for (int64_t out : options.channels) {
    blocks_->push_back(nn::Conv2d(nn::Conv2dOptions(in, out, 3).stride(2).padding(1).bias(false)));
    blocks_->push_back(nn::BatchNorm2d(out));
    blocks_->push_back(nn::ReLU());
    in = out;
  }
  projection_ = register_module("projection", nn::Linear(in, options.features));
}

torch::Tensor ObjectEncoderImpl::forward(const torch::Tensor& crop) {
  if (crop.dim() != 4 || crop.size(1) != options_.input_channels)
    throw_internal_error("object encoder", "expects input of shape [B, " +
                                               std::to_string(options_.input_channels) + ", H, W]");
  return projection_(blocks_->forward(crop).mean({2, 3}));
}

}  // namespace fbd::models
