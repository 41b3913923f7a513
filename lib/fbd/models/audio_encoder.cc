#include "fbd/models/audio_encoder.h"

#include "fbd/core/error.h"

namespace fbd::models {

AudioEncoderImpl::AudioEncoderImpl(const AudioEncoderOptions& options) : options_(options) {
  const char* what = "audio encoder options";
  if (options.embedding_dim < 1) throw_input_error(what, "must be at least 1", "embedding_dim");
  if (options.material_classes < 1)
    throw_input_error(what, "must be at least 1", "material_classes");
  if (options.object_classes < 0) throw_input_error(what, "must not be negative", "object_classes");
  log_mel_ = register_module("log_mel", LogMel(options.log_mel));
  resnet_ = register_module("resnet", ResNet18(options.resnet));
  projection_ = register_module(
      "projection", torch::nn::Linear(resnet_->feature_channels(), options.embedding_dim));
  material_head_ = register_module(
      "material_head", torch::nn::Linear(options.embedding_dim, options.material_classes));
  if (options.object_classes > 0)
    object_head_ = register_module(
        "object_head", torch::nn::Linear(options.embedding_dim, options.object_classes));
}

torch::Tensor AudioEncoderImpl::embed(const torch::Tensor& audio) {
  return torch::relu(projection_(resnet_(log_mel_(audio))));
}

AudioClassLogits AudioEncoderImpl::classify(const torch::Tensor& audio) {
  const torch::Tensor embedding = embed(audio);
  AudioClassLogits logits;
  logits.material = material_head_(embedding);
  if (!object_head_.is_empty()) logits.object = object_head_(embedding);
  return logits;
}

}  // namespace fbd::models
