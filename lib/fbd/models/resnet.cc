#include "fbd/models/resnet.h"

#include <string>

#include "fbd/core/error.h"

namespace fbd::models {

namespace nn = torch::nn;

namespace {
// Batch norm follows every convolution, so the convolutions carry no bias.
nn::Conv2d conv(int64_t in, int64_t out, int64_t kernel, int64_t stride, int64_t padding) {
  return nn::Conv2d(nn::Conv2dOptions(in, out, kernel).stride(stride).padding(padding).bias(false));
}
}  // namespace

BasicBlockImpl::BasicBlockImpl(int64_t in_channels, int64_t out_channels, int64_t stride)
    : conv1_(register_module("conv1", conv(in_channels, out_channels, 3, stride, 1))),
      bn1_(register_module("bn1", nn::BatchNorm2d(out_channels))),
      conv2_(register_module("conv2", conv(out_channels, out_channels, 3, 1, 1))),
      bn2_(register_module("bn2", nn::BatchNorm2d(out_channels))) {
  if (stride != 1 || in_channels != out_channels)
    projection_ =
        register_module("projection", nn::Sequential(conv(in_channels, out_channels, 1, stride, 0),
                                                     nn::BatchNorm2d(out_channels)));
}

torch::Tensor BasicBlockImpl::forward(const torch::Tensor& x) {
  torch::Tensor y = torch::relu(bn1_(conv1_(x)));
  y = bn2_(conv2_(y));
  const torch::Tensor shortcut = projection_.is_empty() ? x : projection_->forward(x);
  return torch::relu(y + shortcut);
}

ResNet18Impl::ResNet18Impl(const ResNetOptions& options) : options_(options) {
  if (options.input_channels < 1 || options.base_width < 1)
    throw_input_error("resnet options", "input_channels and base_width must be at least 1");
  const int64_t w = options.base_width;
  stem_conv_ = register_module("stem_conv", conv(options.input_channels, w, 7, 2, 3));
  stem_bn_ = register_module("stem_bn", nn::BatchNorm2d(w));
  stem_pool_ =
      register_module("stem_pool", nn::MaxPool2d(nn::MaxPool2dOptions(3).stride(2).padding(1)));
  // ResNet-18: two blocks per stage; every stage after the first halves the
  // resolution in its first block and doubles the width.
  const std::vector<int64_t> widths = stage_channels();
  for (int stage = 1; stage <= 4; ++stage) {
    const int64_t in = widths[stage - 1], out = widths[stage];
    const int64_t stride = stage == 1 ? 1 : 2;
    layers_.push_back(
        register_module("layer" + std::to_string(stage),
                        nn::Sequential(BasicBlock(in, out, stride), BasicBlock(out, out, 1))));
  }
}

std::vector<int64_t> ResNet18Impl::stage_channels() const {
  const int64_t w = options_.base_width;
  return {w, w, 2 * w, 4 * w, 8 * w};
}

ResNetFeatures ResNet18Impl::features(const torch::Tensor& x) {
  ResNetFeatures out;
  torch::Tensor y = torch::relu(stem_bn_(stem_conv_(x)));
  out.stages.push_back(y);
  y = stem_pool_(y);
  for (auto& layer : layers_) {
    y = layer->forward(y);
    out.stages.push_back(y);
  }
  out.pooled = y.mean({2, 3});
  return out;
}

torch::Tensor ResNet18Impl::forward(const torch::Tensor& x) {
  return features(x).pooled;
}

}  // namespace fbd::models
