// fbd-simulate: writes a simulated recording-day dataset (docs/simulator.md).
#include "fbd/core/error.h"
#include "fbd/sim/dataset_writer.h"
#include "fbd/sim/sim_config.h"
#include "fbd/tool/command.h"
#include "fbd/tool/field_options.h"

int main(int argc, char** argv) {
  fbd::tool::Command cmd("fbd-simulate",
                         "Simulate phone recordings of collisions with Livox anchor scans and ground "
                         "truth, in the formats of a real recording day. Defaults shown are those of "
                         "the quick profile; --profile changes them and any option overrides.");
  fbd::tool::FieldOptions<fbd::sim::SimulationConfig> fields(
      cmd.app(), fbd::sim::simulation_profile("quick"),
      [](auto v) { fbd::sim::visit_simulation_fields(v); });
  cmd.app().get_option("--out")->required();
  return cmd.run(argc, argv, [&] {
    const auto config = fields.apply(fbd::sim::simulation_profile(fields.parsed().profile));
    const auto summary = fbd::sim::simulate_dataset(config);
    if (!summary.failed.empty())
      throw fbd::Error(fbd::ErrorKind::kInternal, config.out.string(),
                       std::to_string(summary.failed.size()) + " clip(s) failed (listed above)");
  });
}
