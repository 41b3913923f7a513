// The documented default configs in configs/ must list every option of their
// command, so the files never fall behind the code.
#include <gtest/gtest.h>

#include "fbd/core/atomic_file.h"
#include "fbd/core/config_text.h"
#include "fbd/dataset/build_config.h"
#include "fbd/sim/sim_config.h"

namespace fbd {
namespace {

template <typename Visit>
void expect_all_keys(const std::string& file, Visit visit) {
  const std::string text = read_text_file(std::string(FBD_SOURCE_DIR) + "/configs/" + file);
  int keys = 0;
  visit([&](const char* name, auto, const char* help) {
    ++keys;
    EXPECT_NE(text.find("# " + ConfigText::flag_name(name) + " = "), std::string::npos) << file << ": " << name;
    EXPECT_NE(text.find(help), std::string::npos) << file << ": help of " << name;
  });
  EXPECT_GT(keys, 10);
}

TEST(Configs, SimulateConfigDocumentsEveryOption) {
  expect_all_keys("fbd-simulate.toml", [](auto v) { sim::visit_simulation_fields(v); });
}

TEST(Configs, BuildDatasetConfigDocumentsEveryOption) {
  expect_all_keys("fbd-build-dataset.toml", [](auto v) { dataset::visit_build_fields(v); });
}

}  // namespace
}  // namespace fbd
