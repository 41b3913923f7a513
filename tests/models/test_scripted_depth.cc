// ScriptedDepthNet against TorchScript networks whose answer is a known
// function of their input (tests/models/make_scripted_depth.py writes them at
// test time), so the expected maps are computed here from the options alone:
// the resizes, the normalisation and the input size must all be right for the
// values to match. The wrong kinds of file must fail at construction, naming
// the file.
#include <gtest/gtest.h>
#include <torch/torch.h>
#include <unistd.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "../support/temp_dir.h"
#include "fbd/core/error.h"
#include "fbd/models/scripted_depth.h"

namespace fbd::models {
namespace {

namespace fs = std::filesystem;

// The fixtures' depth: 1 + 10 · the mean over channels of the normalised colour.
double affine_depth(const std::array<double, 3>& rgb, const ScriptedDepthOptions& o) {
  double sum = 0;
  for (int c = 0; c < 3; ++c) sum += (rgb[c] - o.mean[c]) / o.std[c];
  return 1 + 10 * sum / 3;
}

torch::Tensor constant_image(const std::array<double, 3>& rgb, int64_t h, int64_t w) {
  auto image = torch::empty({3, h, w});
  for (int c = 0; c < 3; ++c) image[c].fill_(rgb[c]);
  return image;
}

// Grey level (x + y) / (h + w) on all channels: linear, so a correct bilinear
// resize reproduces it exactly away from the borders, and a misaligned one
// (align_corners true, a half-pixel shift) does not.
torch::Tensor ramp_image(int64_t h, int64_t w) {
  const auto y = torch::arange(h, torch::kFloat).view({h, 1});
  const auto x = torch::arange(w, torch::kFloat).view({1, w});
  return ((x + y) / static_cast<float>(h + w)).unsqueeze(0).expand({3, h, w}).contiguous();
}

double max_abs_diff(const torch::Tensor& a, const torch::Tensor& b) {
  return (a - b).abs().max().item<double>();
}

// Runs a command, returning its exit status and what it printed.
int run_capturing(const std::string& command, std::string* output) {
  FILE* pipe = popen((command + " 2>&1").c_str(), "r");
  if (!pipe) return -1;
  char buffer[4096];
  size_t n;
  while ((n = fread(buffer, 1, sizeof buffer, pipe)) > 0) output->append(buffer, n);
  return pclose(pipe);
}

// The error `make` throws, or a failure when it throws none.
template <typename F>
fbd::Error error_from(F make) {
  try {
    make();
  } catch (const fbd::Error& e) {
    return e;
  }
  ADD_FAILURE() << "no fbd::Error";
  return fbd::Error(ErrorKind::kInternal, "", "");
}

// One folder of fixtures for the suite: importing torch in Python takes seconds.
class ScriptedDepth : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new fs::path(fs::temp_directory_path() /
                        ("fbd_ScriptedDepth_" + std::to_string(::getpid())));
    fs::remove_all(*dir_);
    fs::create_directories(*dir_);
    problem_ = new std::string;
    if (fbd::testing::run_quiet("/usr/bin/python3 -c 'import torch'") != 0) {
      *problem_ =
          "/usr/bin/python3 cannot import torch, which writes the TorchScript fixtures: run "
          "scripts/install-deps.sh (it installs python3-torch)";
      return;
    }
    std::string output;
    const std::string command =
        "/usr/bin/python3 " FBD_SOURCE_DIR "/tests/models/make_scripted_depth.py " + dir_->string();
    if (run_capturing(command, &output) != 0) *problem_ = command + " failed:\n" + output;
  }
  static void TearDownTestSuite() {
    if (!std::getenv("FBD_KEEP_TEST_FILES")) fs::remove_all(*dir_);
    delete dir_;
    delete problem_;
  }
  void SetUp() override { ASSERT_TRUE(problem_->empty()) << *problem_; }

  static std::string fixture(const std::string& name) { return (*dir_ / name).string(); }

  static fs::path* dir_;
  static std::string* problem_;
};
fs::path* ScriptedDepth::dir_ = nullptr;
std::string* ScriptedDepth::problem_ = nullptr;

// ---- values ---------------------------------------------------------------------------------

TEST_F(ScriptedDepth, AConstantImageGivesTheDepthOfItsNormalisedColourAtTheFrameSize) {
  // 70 × 100 is fed as 70 × 98 (multiples of 14) and the map resized back.
  const ScriptedDepthOptions options;
  ScriptedDepthNet net(fixture("affine.pt"), options);
  const std::array<double, 3> rgb{0.2, 0.4, 0.8};
  const torch::Tensor depth = net.predict(constant_image(rgb, 70, 100));
  ASSERT_EQ(depth.sizes().vec(), (std::vector<int64_t>{70, 100}));
  EXPECT_EQ(depth.scalar_type(), torch::kFloat);
  EXPECT_TRUE(depth.device().is_cpu());
  EXPECT_FALSE(depth.requires_grad());
  EXPECT_LT(max_abs_diff(depth, torch::full({70, 100}, affine_depth(rgb, options))), 1e-4);

  // The same colour as uint8: 51, 102, 204 are 0.2, 0.4, 0.8 of 255.
  auto bytes = torch::empty({3, 70, 100}, torch::kByte);
  bytes[0].fill_(51);
  bytes[1].fill_(102);
  bytes[2].fill_(204);
  EXPECT_LT(max_abs_diff(net.predict(bytes), depth), 1e-5);
}

TEST_F(ScriptedDepth, TheMeanAndStdOptionsNormaliseTheInput) {
  ScriptedDepthOptions options;
  options.mean = {0.1, 0.2, 0.3};
  options.std = {0.1, 1, 2};
  ScriptedDepthNet net(fixture("affine.pt"), options);
  const std::array<double, 3> rgb{0.6, 0.1, 0.9};
  // (0.5/0.1 − 0.1/1 + 0.6/2) / 3 · 10 + 1 ≈ 18.3, against ≈ 4.7 with ImageNet's statistics.
  const double expected = affine_depth(rgb, options);
  ASSERT_GT(std::abs(expected - affine_depth(rgb, ScriptedDepthOptions{})), 1);
  EXPECT_LT(max_abs_diff(net.predict(constant_image(rgb, 56, 84)), torch::full({56, 84}, expected)),
            1e-4);
}

TEST_F(ScriptedDepth, AHalfResolutionMapOfARampIsResizedBackInPlace) {
  // Fed at 4/3 of the frame's width, answered at half that, resized by 3/2:
  // three resizes, every one of which must keep pixel centres aligned.
  ScriptedDepthOptions options;
  options.multiple_of = 2;
  options.input_height = 80;
  options.input_width = 120;
  ScriptedDepthNet net(fixture("half.pt"), options);
  const int64_t h = 60, w = 90;
  const torch::Tensor image = ramp_image(h, w);
  const torch::Tensor depth = net.predict(image);
  ASSERT_EQ(depth.sizes().vec(), (std::vector<int64_t>{h, w}));
  // The expected map, pixel by pixel, from the image's grey level.
  torch::Tensor expected = torch::empty({h, w});
  auto e = expected.accessor<float, 2>();
  auto g = image.accessor<float, 3>();
  for (int64_t y = 0; y < h; ++y)
    for (int64_t x = 0; x < w; ++x) {
      const double grey = g[0][y][x];
      e[y][x] = static_cast<float>(affine_depth({grey, grey, grey}, options));
    }
  // Bilinear resizes clamp at the borders; the interior must be exact.
  using torch::indexing::Slice;
  const auto interior = Slice(3, -3);
  EXPECT_LT(max_abs_diff(depth.index({interior, interior}), expected.index({interior, interior})),
            1e-3);
  // The map's range spans the ramp's, so a constant answer could not pass.
  EXPECT_GT(depth.max().item<double>() - depth.min().item<double>(), 30);
}

TEST_F(ScriptedDepth, TheInputSizeReachesTheNetwork) {
  // size.pt answers 1000 · h + w for an input of h × w.
  // 90 × 110 rounds up on one axis and down on the other for both multiples.
  const int64_t h = 90, w = 110;
  const auto fed_size = [&](const ScriptedDepthOptions& options) {
    ScriptedDepthNet net(fixture("size.pt"), options);
    const torch::Tensor map = net.predict(torch::rand({3, h, w}));
    EXPECT_EQ(map.sizes().vec(), (std::vector<int64_t>{h, w}));
    // Constant up to the float rounding of the resize back to the frame.
    EXPECT_NEAR(map.min().item<double>(), map.max().item<double>(), 0.05);
    return std::round(map.mean().item<double>());
  };
  // 0: the frame's size, rounded to the nearest multiple.
  ScriptedDepthOptions vit;
  vit.multiple_of = 14;
  EXPECT_EQ(fed_size(vit), 1000 * 84 + 112);  // 90 → 6 · 14, 110 → 8 · 14
  ScriptedDepthOptions cnn;
  cnn.multiple_of = 32;
  EXPECT_EQ(fed_size(cnn), 1000 * 96 + 96);  // 90 → 3 · 32, 110 → 3 · 32
  ScriptedDepthOptions fixed;
  fixed.input_height = 42;
  fixed.input_width = 56;
  EXPECT_EQ(fed_size(fixed), 1000 * 42 + 56);
  ScriptedDepthOptions width_only;
  width_only.input_width = 140;
  EXPECT_EQ(fed_size(width_only), 1000 * 84 + 140);
  ScriptedDepthNet net(fixture("size.pt"), vit);
  EXPECT_EQ(net.input_size(h, w), (std::array<int64_t, 2>{84, 112}));
  EXPECT_EQ(net.input_size(3, 5), (std::array<int64_t, 2>{14, 14}));  // never below one multiple
}

// ---- what the network returns ---------------------------------------------------------------

TEST_F(ScriptedDepth, ADictIsReadByItsDepthKeyNotItsFirstEntry) {
  const torch::Tensor image = ramp_image(42, 56);
  const torch::Tensor expected = ScriptedDepthNet(fixture("affine.pt")).predict(image);
  const torch::Tensor depth = ScriptedDepthNet(fixture("dict.pt")).predict(image);
  EXPECT_LT(max_abs_diff(depth, expected), 1e-5);
  EXPECT_GT(depth.max().item<double>() - 0.5, 1);  // not the confidence
}

TEST_F(ScriptedDepth, ATracedTupleIsReadByItsFirstTensor) {
  // Traced at 28 × 42, run at 42 × 56: its first tensor is [1, h, w].
  const torch::Tensor image = ramp_image(42, 56);
  const torch::Tensor expected = ScriptedDepthNet(fixture("affine.pt")).predict(image);
  EXPECT_LT(max_abs_diff(ScriptedDepthNet(fixture("tuple.pt")).predict(image), expected), 1e-5);
}

TEST_F(ScriptedDepth, NonFiniteValuesBecomeZeroAndTheRestIsKept) {
  // holes.pt: +inf in the first column, NaN in the last row. The input is the
  // frame's size, so nothing is resized.
  ScriptedDepthOptions options;
  options.multiple_of = 1;
  ScriptedDepthNet net(fixture("holes.pt"), options);
  const std::array<double, 3> rgb{0.3, 0.5, 0.7};
  const torch::Tensor depth = net.predict(constant_image(rgb, 20, 30));
  using torch::indexing::Slice;
  EXPECT_TRUE(torch::isfinite(depth).all().item<bool>());
  EXPECT_EQ(depth.index({Slice(), 0}).abs().max().item<double>(), 0);
  EXPECT_EQ(depth.index({-1, Slice()}).abs().max().item<double>(), 0);
  const torch::Tensor rest = depth.index({Slice(0, -1), Slice(1, torch::indexing::None)});
  EXPECT_LT(max_abs_diff(rest, torch::full_like(rest, affine_depth(rgb, options))), 1e-4);
}

// ---- errors ---------------------------------------------------------------------------------

TEST_F(ScriptedDepth, AClassifierIsAClearErrorNamingTheFileAndTheShape) {
  const std::string path = fixture("classifier.pt");
  const fbd::Error e = error_from([&] { ScriptedDepthNet net(path); });
  EXPECT_EQ(e.kind(), ErrorKind::kInput);
  EXPECT_EQ(e.subject(), path);
  EXPECT_NE(e.reason().find("[1, 1000]"), std::string::npos) << e.what();
  EXPECT_NE(e.reason().find("depth map"), std::string::npos) << e.what();
}

TEST_F(ScriptedDepth, AViTEncodersTokensAreNotADepthMap) {
  // [1, 257, 768] has the rank of a [1, h, w] map but not the input's shape.
  const std::string path = fixture("tokens.pt");
  const fbd::Error e = error_from([&] { ScriptedDepthNet net(path); });
  EXPECT_EQ(e.kind(), ErrorKind::kInput);
  EXPECT_EQ(e.subject(), path);
  EXPECT_NE(e.reason().find("[1, 257, 768]"), std::string::npos) << e.what();
}

TEST_F(ScriptedDepth, AnOutputWithoutTensorsIsAClearErrorSayingWhatCameBack) {
  const std::string path = fixture("not_tensors.pt");
  const fbd::Error e = error_from([&] { ScriptedDepthNet net(path); });
  EXPECT_EQ(e.kind(), ErrorKind::kInput);
  EXPECT_EQ(e.subject(), path);
  EXPECT_NE(e.reason().find("a tuple (Int, String)"), std::string::npos) << e.what();
}

TEST_F(ScriptedDepth, NaNEverywhereIsAClearError) {
  const std::string path = fixture("nan.pt");
  const fbd::Error e = error_from([&] { ScriptedDepthNet net(path); });
  EXPECT_EQ(e.kind(), ErrorKind::kInput);
  EXPECT_EQ(e.subject(), path);
  EXPECT_NE(e.reason().find("no finite value"), std::string::npos) << e.what();
}

TEST_F(ScriptedDepth, ANetworkThatFailsOnTheProbeSaysWhyAndRunsAtItsOwnSize) {
  const std::string path = fixture("fixed_size.pt");
  const fbd::Error e = error_from([&] { ScriptedDepthNet net(path); });
  EXPECT_EQ(e.kind(), ErrorKind::kInput);
  EXPECT_EQ(e.subject(), path);
  EXPECT_NE(e.reason().find("[1, 3, 224, 224]"), std::string::npos) << e.what();
  EXPECT_NE(e.reason().find("only takes 518 x 518"), std::string::npos) << e.what();
  EXPECT_EQ(e.reason().find("Traceback"), std::string::npos) << e.what();
  ScriptedDepthOptions options;
  options.input_width = options.input_height = 518;
  ScriptedDepthNet net(path, options);
  const std::array<double, 3> rgb{0.5, 0.5, 0.5};
  EXPECT_LT(max_abs_diff(net.predict(constant_image(rgb, 30, 40)),
                         torch::full({30, 40}, affine_depth(rgb, options))),
            1e-4);
}

TEST_F(ScriptedDepth, FilesThatAreNotTorchScriptAreClearErrorsNamingTheFile) {
  {
    std::ofstream(fixture("notes.txt")) << "depth anything v2, metric, vitl\n";
    std::ofstream(fixture("empty.pt"));
    fs::create_directories(fixture("folder.pt"));
  }
  for (const char* name : {"notes.txt", "empty.pt", "missing.pt", "folder.pt", "state_dict.pt"}) {
    SCOPED_TRACE(name);
    const std::string path = fixture(name);
    const fbd::Error e = error_from([&] { ScriptedDepthNet net(path); });
    EXPECT_EQ(e.kind(), ErrorKind::kInput);
    EXPECT_EQ(e.subject(), path);
    EXPECT_FALSE(e.reason().empty());
    EXPECT_EQ(e.reason().find('\n'), std::string::npos) << e.what();
  }
  const fbd::Error state_dict = error_from([&] { ScriptedDepthNet net(fixture("state_dict.pt")); });
  EXPECT_NE(state_dict.reason().find("torch.jit.trace"), std::string::npos) << state_dict.what();
  const fbd::Error text = error_from([&] { ScriptedDepthNet net(fixture("notes.txt")); });
  EXPECT_NE(text.reason().find("not a TorchScript network"), std::string::npos) << text.what();
}

TEST_F(ScriptedDepth, BadImagesAndOptionsAreClearErrors) {
  const std::string path = fixture("affine.pt");
  ScriptedDepthNet net(path);
  for (const torch::Tensor& image :
       {torch::rand({70, 100, 3}), torch::rand({1, 3, 70, 100}), torch::rand({1, 70, 100}),
        torch::zeros({3, 70, 100}, torch::kInt)}) {
    const fbd::Error e = error_from([&] { net.predict(image); });
    EXPECT_EQ(e.kind(), ErrorKind::kInput);
    EXPECT_EQ(e.subject(), path);
    EXPECT_EQ(e.field(), "rgb");
  }
  ScriptedDepthOptions odd_width;
  odd_width.input_width = 100;  // not a multiple of 14
  EXPECT_EQ(error_from([&] { ScriptedDepthNet n(path, odd_width); }).field(), "input_width");
  ScriptedDepthOptions zero_std;
  zero_std.std = {0.2, 0, 0.2};
  EXPECT_EQ(error_from([&] { ScriptedDepthNet n(path, zero_std); }).field(), "std");
}

}  // namespace
}  // namespace fbd::models
