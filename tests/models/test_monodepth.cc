// Monodepth2's depth network: output shapes per scale, the published
// parameter count, and the decoder's wiring against a forward pass computed
// by hand for fixed weights.
#include <gtest/gtest.h>
#include <torch/torch.h>

#include <cmath>
#include <cstdint>
#include <vector>

#include "fbd/core/error.h"
#include "fbd/models/monodepth.h"
#include "fbd/models/parameter_count.h"

namespace fbd::models {
namespace {

using Shape = std::vector<int64_t>;

TEST(Monodepth, DisparityAtFourScales) {
  torch::manual_seed(0);
  Monodepth net;
  net->eval();
  torch::NoGradGuard no_grad;
  const auto disparity = net->forward(torch::rand({2, 3, 64, 96}));
  ASSERT_EQ(disparity.size(), 4u);
  for (size_t s = 0; s < 4; ++s) {
    EXPECT_EQ(disparity[s].sizes().vec(), (Shape{2, 1, 64 >> s, 96 >> s})) << s;
    EXPECT_GT(disparity[s].min().item<double>(), 0.0);  // a sigmoid's range
    EXPECT_LT(disparity[s].max().item<double>(), 1.0);
  }
  // Fewer scales, fewer heads.
  MonodepthOptions two;
  two.scales = 2;
  Monodepth small(two);
  small->eval();
  EXPECT_EQ(small->forward(torch::rand({1, 3, 64, 64})).size(), 2u);
}

TEST(Monodepth, RejectsSidesThatAreNotMultiplesOf32AndPredictsAtAnySize) {
  Monodepth net;
  net->eval();
  torch::NoGradGuard no_grad;
  EXPECT_THROW(net->forward(torch::rand({1, 3, 50, 64})), fbd::Error);
  EXPECT_THROW(net->forward(torch::rand({1, 3, 32, 64})), fbd::Error);  // 1 px at 1/32
  const torch::Tensor depth = net->predict_depth(torch::rand({1, 3, 50, 70}));
  EXPECT_EQ(depth.sizes().vec(), (Shape{1, 1, 50, 70}));
  EXPECT_GE(depth.min().item<double>(), 0.1 - 1e-4);
  EXPECT_LE(depth.max().item<double>(), 100 + 1e-2);
}

TEST(Monodepth, DisparityToDepthSpansTheConfiguredRange) {
  Monodepth net;
  const torch::Tensor d = net->depth_from_disparity(torch::tensor({0.0, 1.0, 0.5}));
  EXPECT_NEAR(d[0].item<double>(), 100.0, 1e-3);
  EXPECT_NEAR(d[1].item<double>(), 0.1, 1e-6);
  // Halfway in disparity: 1 / (0.01 + 0.5 (10 − 0.01)).
  EXPECT_NEAR(d[2].item<double>(), 1 / (0.01 + 0.5 * 9.99), 1e-6);
}

TEST(Monodepth, PadsToMultiplesOf32ByReflectionOrWithAValue) {
  const torch::Tensor x = torch::arange(1, 1 + 2 * 40 * 33, torch::kFloat).reshape({1, 2, 40, 33});
  const torch::Tensor image = pad_to_32(x, true);
  EXPECT_EQ(image.sizes().vec(), (Shape{1, 2, 64, 64}));
  // Reflection: the row after the last mirrors the one before the last.
  EXPECT_TRUE(torch::equal(image.select(2, 40).slice(2, 0, 33), x.select(2, 38)));
  EXPECT_TRUE(torch::equal(image.slice(2, 0, 40).slice(3, 0, 33), x));
  const torch::Tensor target = pad_to_32(x, false, 0);
  EXPECT_EQ(target.slice(2, 40).abs().sum().item<double>(), 0.0);
  EXPECT_TRUE(torch::equal(pad_to_32(image, true), image));  // already a multiple
}

TEST(Monodepth, HasThePublishedParameterCount) {
  // ResNet-18 without its classifier (11,176,512) plus the decoder: for
  // i = 4 … 0 a 3×3 convolution from the deeper width (512 at i = 4) to
  // 16·2^i, and one from that plus the skip's channels to 16·2^i; four 3×3
  // heads to one channel. 14.3 million in all, as published.
  const std::vector<int64_t> enc = {64, 64, 128, 256, 512}, dec = {16, 32, 64, 128, 256};
  int64_t decoder = 0;
  for (int i = 4; i >= 0; --i) {
    const int64_t in0 = i == 4 ? enc[4] : dec[i + 1], in1 = dec[i] + (i > 0 ? enc[i - 1] : 0);
    decoder += in0 * dec[i] * 9 + dec[i] + in1 * dec[i] * 9 + dec[i];
  }
  for (int s = 0; s < 4; ++s) decoder += dec[s] * 9 + 1;
  EXPECT_EQ(decoder, 3152724);
  EXPECT_EQ(parameter_count(*Monodepth()), 11176512 + decoder);
}

double elu(double v) {
  return v > 0 ? v : std::exp(v) - 1;
}
double sigmoid(double v) {
  return 1 / (1 + std::exp(-v));
}

TEST(Monodepth, DecoderForwardMatchesAHandComputationForFixedWeights) {
  // Every 3×3 kernel averages its input (weight 1 / (9 · in), bias 0) and the
  // heads add a bias: on constant encoder maps each block's output is then a
  // channel-weighted mean of its inputs through an ELU, which the test
  // follows by hand. A wrong width, skip, order or activation changes it.
  const std::vector<int64_t> enc = {64, 64, 128, 256, 512};
  MonodepthOptions options;
  MonodepthDecoder decoder(enc, options);
  const double head_bias = 0.25;
  {
    torch::NoGradGuard no_grad;
    for (auto& p : decoder->named_parameters()) {
      if (p.key().find("weight") != std::string::npos)
        p.value().fill_(1.0 / (9.0 * static_cast<double>(p.value().size(1))));
      else
        p.value().fill_(p.key().find("dispconv") != std::string::npos ? head_bias : 0.0);
    }
  }
  const std::vector<double> a = {0.3, -0.8, 1.2, -0.5, 0.7};
  std::vector<torch::Tensor> stages;
  for (size_t k = 0; k < 5; ++k)
    stages.push_back(torch::full({1, enc[k], 64 >> (k + 1), 96 >> (k + 1)}, a[k]));
  torch::NoGradGuard no_grad;
  const auto disparity = decoder->forward(stages);

  const auto& dec = options.decoder_channels;
  double x = a[4];
  std::vector<double> expected(4);
  for (int i = 4; i >= 0; --i) {
    x = elu(x);
    if (i > 0) x = (dec[i] * x + enc[i - 1] * a[i - 1]) / static_cast<double>(dec[i] + enc[i - 1]);
    x = elu(x);
    if (i < 4) expected[i] = sigmoid(x + head_bias);
  }
  for (size_t s = 0; s < 4; ++s) {
    EXPECT_EQ(disparity[s].sizes().vec(), (Shape{1, 1, 64 >> s, 96 >> s}));
    EXPECT_NEAR(disparity[s].min().item<double>(), expected[s], 1e-5) << s;
    EXPECT_NEAR(disparity[s].max().item<double>(), expected[s], 1e-5) << s;
  }
}

}  // namespace
}  // namespace fbd::models
