// The documented default configs in configs/ must list every option of their
// command, so the files never fall behind the code.
#include <gtest/gtest.h>

#include "../support/config_keys.h"
#include "fbd/dataset/build_config.h"
#include "fbd/sim/sim_config.h"

namespace fbd {
namespace {

template <typename Config, typename Visit>
void expect_all_keys(const std::string& file, const Config& defaults, Visit visit) {
  testing::expect_config_file_lists_every_key(file, defaults, visit, 10);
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
