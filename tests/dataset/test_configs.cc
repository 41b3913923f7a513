// The documented default configs in configs/ must list every option of their
// command, so the files never fall behind the code.
#include <gtest/gtest.h>

#include "fbd/core/atomic_file.h"
#include "fbd/core/config_text.h"
#include "fbd/dataset/build_config.h"
#include "fbd/sim/sim_config.h"

namespace fbd {
namespace {

// Every field appears as "# key = <its default>" with its help text above it.
template <typename Config, typename Visit>
void expect_all_keys(const std::string& file, const Config& defaults, Visit visit) {
  const std::string text = read_text_file(std::string(FBD_SOURCE_DIR) + "/configs/" + file);
  int keys = 0;
  visit([&](const char* name, auto member, const char* help) {
    ++keys;
    ConfigText line;
    line.add(ConfigText::flag_name(name), defaults.*member);
    std::string expected = "# " + line.str();
    if (!expected.empty() && expected.back() == '\n') expected.pop_back();
    EXPECT_NE(text.find(expected + "\n"), std::string::npos) << file << ": want '" << expected << "'";
    EXPECT_NE(text.find(help), std::string::npos) << file << ": help of " << name;
  });
  EXPECT_GT(keys, 10);
}

TEST(Configs, SimulateConfigDocumentsEveryOption) {
  expect_all_keys("fbd-simulate.toml", sim::simulation_profile("quick"),
                  [](auto v) { sim::visit_simulation_fields(v); });
}

TEST(Configs, BuildDatasetConfigDocumentsEveryOption) {
  expect_all_keys("fbd-build-dataset.toml", dataset::BuildConfig{},
                  [](auto v) { dataset::visit_build_fields(v); });
}

}  // namespace
}  // namespace fbd
