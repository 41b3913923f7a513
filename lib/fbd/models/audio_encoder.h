#pragma once
// The audio feature extractor: log-mel image -> ResNet-18 -> a 256-d
// embedding. Pretrained as a classifier of the impact's material (and
// optionally the object), then used without its heads inside MAVNet, where its
// weights keep training.
#include <torch/nn.h>

#include <cstdint>

#include "fbd/core/material.h"
#include "fbd/models/log_mel.h"
#include "fbd/models/resnet.h"

namespace fbd::models {

struct AudioEncoderOptions {
  LogMelOptions log_mel;
  ResNetOptions resnet{/*input_channels=*/1};  // the log-mel image has one channel
  int64_t embedding_dim = 256;                 // the study's audio feature size
  int64_t material_classes = static_cast<int64_t>(kAllMaterials.size());
  int64_t object_classes = 0;  // 0: no object head
};

struct AudioClassLogits {
  torch::Tensor material;  // [B, material_classes]
  torch::Tensor object;    // [B, object_classes]; undefined without the object head
};

struct AudioEncoderImpl : torch::nn::Module {
  explicit AudioEncoderImpl(const AudioEncoderOptions& options = {});
  // [B, samples] -> [B, embedding_dim], non-negative (after a ReLU).
  torch::Tensor embed(const torch::Tensor& audio);
  torch::Tensor forward(const torch::Tensor& audio) { return embed(audio); }
  // Pretraining: class logits (for cross-entropy) from the embedding.
  AudioClassLogits classify(const torch::Tensor& audio);
  const AudioEncoderOptions& options() const { return options_; }

 private:
  AudioEncoderOptions options_;
  LogMel log_mel_{nullptr};
  ResNet18 resnet_{nullptr};
  torch::nn::Linear projection_{nullptr};
  torch::nn::Linear material_head_{nullptr};
  torch::nn::Linear object_head_{nullptr};  // empty without object classes
};
TORCH_MODULE(AudioEncoder);

}  // namespace fbd::models
