#include "fbd/models/transposed_conv2x.h"

namespace fbd::models {

namespace nn = torch::nn;

TransposedConv2xImpl::TransposedConv2xImpl(int64_t in_channels, int64_t out_channels,
                                           bool with_bias) {
  // Drawn by ConvTranspose2d itself, so a seeded network starts where it did.
  nn::ConvTranspose2d reference(nn::ConvTranspose2dOptions(in_channels, out_channels, 4)
                                    .stride(2)
                                    .padding(1)
                                    .bias(with_bias));
  weight = register_parameter("weight", reference->weight.detach().clone());
  if (with_bias) bias = register_parameter("bias", reference->bias.detach().clone());
}

namespace {

// taps[phase][offset][k]: the kernel row (or column) k that input offset
// -1/0/+1 meets in an output of that phase. Output 2m takes inputs m-1 (k 3)
// and m (k 1); output 2m+1 takes m (k 2) and m+1 (k 0).
torch::Tensor phase_taps() {
  torch::Tensor t = torch::zeros({2, 3, 4});
  t[0][0][3] = 1;
  t[0][1][1] = 1;
  t[1][1][2] = 1;
  t[1][2][0] = 1;
  return t;
}

}  // namespace

torch::Tensor TransposedConv2xImpl::forward(const torch::Tensor& x) {
  const int64_t in = weight.size(0), out = weight.size(1);
  // [out, row phase, column phase, in, 3, 3] → the 4*out kernels in pixel
  // shuffle's channel order (c * 4 + row phase * 2 + column phase). The
  // taps are 24 numbers: made per call rather than kept in a static tensor
  // that would outlive LibTorch's allocator at exit.
  const torch::Tensor t = phase_taps().to(weight.options());
  const torch::Tensor kernels =
      torch::einsum("icyx,pay,qbx->cpqiab", {weight, t, t}).reshape({out * 4, in, 3, 3});
  torch::Tensor y = torch::pixel_shuffle(torch::conv2d(x, kernels, {}, /*stride=*/1, /*padding=*/1),
                                         /*upscale_factor=*/2);
  if (bias.defined()) y = y + bias.view({1, out, 1, 1});
  return y;
}

}  // namespace fbd::models
