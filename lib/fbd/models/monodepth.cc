#include "fbd/models/monodepth.h"

#include <string>

#include "fbd/core/error.h"

namespace fbd::models {

namespace nn = torch::nn;
namespace F = torch::nn::functional;

ReflectConvImpl::ReflectConvImpl(int64_t in_channels, int64_t out_channels, bool elu)
    : conv_(register_module("conv", nn::Conv2d(nn::Conv2dOptions(in_channels, out_channels, 3)))),
      elu_(elu) {}

torch::Tensor ReflectConvImpl::forward(const torch::Tensor& x) {
  // Reflection instead of zeros keeps the borders of the depth map free of
  // the dark frame a zero pad draws in.
  torch::Tensor y = conv_(F::pad(x, F::PadFuncOptions({1, 1, 1, 1}).mode(torch::kReflect)));
  return elu_ ? torch::elu(y) : y;
}

MonodepthDecoderImpl::MonodepthDecoderImpl(const std::vector<int64_t>& encoder_channels,
                                           const MonodepthOptions& options)
    : options_(options) {
  const auto& dec = options.decoder_channels;
  if (encoder_channels.size() != 5 || dec.size() != 5)
    throw_input_error("monodepth options", "the decoder needs five encoder maps and five widths");
  if (options.scales < 1 || options.scales > 4)
    throw_input_error("monodepth options", "scales must be 1 to 4");
  upconv0_.resize(5, nullptr);
  upconv1_.resize(5, nullptr);
  // Registered from the deepest block up, the order the forward pass runs.
  for (int i = 4; i >= 0; --i) {
    const int64_t in0 = i == 4 ? encoder_channels[4] : dec[static_cast<size_t>(i) + 1];
    const int64_t out = dec[static_cast<size_t>(i)];
    const int64_t in1 = out + (i > 0 ? encoder_channels[static_cast<size_t>(i) - 1] : 0);
    const std::string tag = std::to_string(i);
    upconv0_[static_cast<size_t>(i)] =
        register_module("upconv_" + tag + "_0", ReflectConv(in0, out, true));
    upconv1_[static_cast<size_t>(i)] =
        register_module("upconv_" + tag + "_1", ReflectConv(in1, out, true));
  }
  for (int64_t s = 0; s < options.scales; ++s)
    dispconv_.push_back(register_module("dispconv_" + std::to_string(s),
                                        ReflectConv(dec[static_cast<size_t>(s)], 1, false)));
}

std::vector<torch::Tensor> MonodepthDecoderImpl::forward(const std::vector<torch::Tensor>& stages) {
  std::vector<torch::Tensor> disparity(static_cast<size_t>(options_.scales));
  torch::Tensor x = stages.at(4);
  for (int i = 4; i >= 0; --i) {
    const size_t k = static_cast<size_t>(i);
    x = upconv0_[k](x);
    x = F::interpolate(
        x,
        F::InterpolateFuncOptions().scale_factor(std::vector<double>{2, 2}).mode(torch::kNearest));
    if (i > 0) x = torch::cat({x, stages[k - 1]}, 1);
    x = upconv1_[k](x);
    if (i < options_.scales) disparity[k] = torch::sigmoid(dispconv_[k](x));
  }
  return disparity;
}

MonodepthImpl::MonodepthImpl(const MonodepthOptions& options) : options_(options) {
  if (!(options.min_depth_m > 0 && options.max_depth_m > options.min_depth_m))
    throw_input_error("monodepth options", "needs 0 < min_depth_m < max_depth_m");
  ResNetOptions r;
  r.input_channels = 3;
  r.base_width = options.encoder_base_width;
  encoder_ = register_module("encoder", ResNet18(r));
  decoder_ = register_module("decoder", MonodepthDecoder(encoder_->stage_channels(), options));
}

std::vector<torch::Tensor> MonodepthImpl::forward(const torch::Tensor& image) {
  // Five halvings, and the deepest map needs two pixels a side to reflect.
  if (image.dim() != 4 || image.size(1) != 3 || image.size(2) % 32 != 0 ||
      image.size(3) % 32 != 0 || image.size(2) < 64 || image.size(3) < 64)
    throw_input_error("monodepth",
                      "expects [B, 3, H, W] with H and W multiples of 32 and at "
                      "least 64, got " +
                          c10::str(image.sizes()));
  // The normalisation the published encoder was trained with.
  const torch::Tensor x = (image - 0.45) / 0.225;
  return decoder_->forward(encoder_->features(x).stages);
}

torch::Tensor MonodepthImpl::depth_from_disparity(const torch::Tensor& disparity) const {
  const double lo = 1 / options_.max_depth_m, hi = 1 / options_.min_depth_m;
  return 1 / (lo + (hi - lo) * disparity);
}

torch::Tensor MonodepthImpl::predict_depth(const torch::Tensor& image) {
  const int64_t h = image.size(2), w = image.size(3);
  const torch::Tensor disparity = forward(pad_to_32(image, true)).front();
  return depth_from_disparity(disparity.slice(2, 0, h).slice(3, 0, w));
}

torch::Tensor pad_to_32(const torch::Tensor& x, bool reflect, double value) {
  const int64_t h = x.size(-2), w = x.size(-1);
  const int64_t ph = (32 - h % 32) % 32, pw = (32 - w % 32) % 32;
  if (ph == 0 && pw == 0) return x;
  if (reflect && (ph >= h || pw >= w))
    throw_input_error("monodepth", "an image of " + std::to_string(w) + "x" + std::to_string(h) +
                                       " is too small to pad to a multiple of 32");
  auto options = F::PadFuncOptions({0, pw, 0, ph});
  if (reflect) return F::pad(x, options.mode(torch::kReflect));
  return F::pad(x, options.mode(torch::kConstant).value(value));
}

}  // namespace fbd::models
