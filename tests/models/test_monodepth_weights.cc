// Monodepth2's published weights through scripts/convert_monodepth2.py into
// the workbench's network: every official tensor lands in exactly one place,
// the right one, and files that do not fit are refused with their name.
#include <gtest/gtest.h>
#include <torch/torch.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>

#include "fbd/core/error.h"
#include "fbd/models/imported_weights.h"
#include "fbd/models/monodepth.h"

namespace fbd::models {
namespace {

namespace fs = std::filesystem;
const std::string kFormat = "fbd-monodepth2-weights";

// Debian's python3-torch (scripts/install-deps.sh) runs the fixture and the
// converter; without it the test fails and says so.
int python(const std::string& args) {
  return std::system(("/usr/bin/python3 " + args + " >/dev/null 2>&1").c_str());
}

class MonodepthWeights : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_EQ(python("-c 'import torch'"), 0)
        << "/usr/bin/python3 cannot import torch: run scripts/install-deps.sh";
    dir_ = fs::temp_directory_path() / ("fbd_monodepth_weights_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  // Writes a stand-in release into `folder` and converts it; the converter's
  // exit status.
  int convert(const std::string& folder, const std::string& fixture_args = "") {
    const fs::path release = dir_ / folder;
    const std::string src = FBD_SOURCE_DIR;
    EXPECT_EQ(python(src + "/tests/models/make_monodepth2_release.py " + release.string() + " " +
                     fixture_args),
              0);
    return python(src + "/scripts/convert_monodepth2.py " + (release / "encoder.pth").string() +
                  " " + (release / "depth.pth").string() + " " + (release / "out.pt").string());
  }
  fs::path dir_;
};

TEST_F(MonodepthWeights, EveryOfficialTensorLandsInExactlyOnePlace) {
  ASSERT_EQ(convert("release"), 0);
  std::map<std::string, int64_t> index_of;  // official name -> its fill value
  std::ifstream keys(dir_ / "release" / "keys.txt");
  int64_t index = 0;
  std::string name;
  while (keys >> index >> name) index_of[name] = index;
  ASSERT_GT(index_of.size(), 100u);

  const ImportedWeights w = read_imported_weights(dir_ / "release" / "out.pt", kFormat);
  EXPECT_EQ(w.trained_width, 640);
  EXPECT_EQ(w.trained_height, 192);
  Monodepth net;
  load_imported_weights(w, *net, dir_ / "release" / "out.pt");

  // Each parameter and buffer is one official tensor (constant, its index),
  // and together they use every official tensor but the classifier once.
  std::map<int64_t, std::string> filled;
  auto check = [&](const std::string& ours, const torch::Tensor& t) {
    const double v = t.to(torch::kDouble).flatten()[0].item<double>();
    EXPECT_EQ(t.to(torch::kDouble).ne(v).sum().item<int64_t>(), 0) << ours << " is not one tensor";
    const int64_t k = static_cast<int64_t>(v);
    EXPECT_EQ(filled.count(k), 0u) << ours << " and " << filled[k] << " hold the same tensor";
    filled[k] = ours;
  };
  for (const auto& p : net->named_parameters(true)) check(p.key(), p.value());
  for (const auto& b : net->named_buffers(true)) check(b.key(), b.value());
  for (const auto& [official, k] : index_of) {
    if (official.rfind("encoder.fc.", 0) == 0) {
      EXPECT_EQ(filled.count(k), 0u) << "the classifier " << official << " was kept";
      continue;
    }
    EXPECT_EQ(filled.count(k), 1u) << official << " found no place in the network";
  }
  // A few places named by the published layout.
  auto at = [&](const std::string& official) { return filled[index_of.at(official)]; };
  EXPECT_EQ(at("encoder.conv1.weight"), "encoder.stem_conv.weight");
  EXPECT_EQ(at("encoder.bn1.running_var"), "encoder.stem_bn.running_var");
  EXPECT_EQ(at("encoder.layer3.0.downsample.0.weight"), "encoder.layer3.0.projection.0.weight");
  EXPECT_EQ(at("decoder.0.conv.conv.weight"), "decoder.upconv_4_0.conv.weight");
  EXPECT_EQ(at("decoder.9.conv.conv.bias"), "decoder.upconv_0_1.conv.bias");
  EXPECT_EQ(at("decoder.10.conv.weight"), "decoder.dispconv_0.conv.weight");
  EXPECT_EQ(at("decoder.13.conv.bias"), "decoder.dispconv_3.conv.bias");
}

TEST_F(MonodepthWeights, AFileThatDoesNotFitIsRefusedByName) {
  // A decoder twice as wide converts (the names are all known) but does not
  // fit the network; nothing is copied.
  ASSERT_EQ(convert("wide", "--wide-decoder"), 0);
  const fs::path out = dir_ / "wide" / "out.pt";
  Monodepth net;
  const torch::Tensor before = net->named_parameters()["decoder.upconv_4_0.conv.weight"].clone();
  try {
    load_imported_weights(read_imported_weights(out, kFormat), *net, out);
    FAIL() << "a wider decoder was loaded";
  } catch (const fbd::Error& e) {
    EXPECT_NE(std::string(e.what()).find(out.string()), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("does not fit"), std::string::npos) << e.what();
  }
  EXPECT_TRUE(torch::equal(before, net->named_parameters()["decoder.upconv_4_0.conv.weight"]));

  // Not a weights file, another format, a missing file.
  const fs::path text = dir_ / "notes.pt";
  std::ofstream(text) << "not weights\n";
  EXPECT_THROW(read_imported_weights(text, kFormat), fbd::Error);
  EXPECT_THROW(read_imported_weights(dir_ / "none.pt", kFormat), fbd::Error);
  EXPECT_THROW(read_imported_weights(out, "fbd-other-weights"), fbd::Error);
}

TEST_F(MonodepthWeights, TheConverterRefusesFilesThatAreNotTheRelease) {
  ASSERT_EQ(convert("release"), 0);
  const fs::path r = dir_ / "release";
  const std::string conv = std::string(FBD_SOURCE_DIR) + "/scripts/convert_monodepth2.py ";
  // Encoder and decoder swapped: the names do not belong where they are.
  EXPECT_NE(python(conv + (r / "depth.pth").string() + " " + (r / "encoder.pth").string() + " " +
                   (dir_ / "swapped.pt").string()),
            0);
  EXPECT_FALSE(fs::exists(dir_ / "swapped.pt"));
  EXPECT_NE(python(conv + (r / "keys.txt").string() + " " + (r / "depth.pth").string() + " " +
                   (dir_ / "text.pt").string()),
            0);
  EXPECT_FALSE(fs::exists(dir_ / "text.pt"));
}

}  // namespace
}  // namespace fbd::models
