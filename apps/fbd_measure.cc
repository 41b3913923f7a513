// fbd-measure: the distance of every impact in a recording (docs/measuring.md).
#include <iostream>

#include "fbd/core/log.h"
#include "fbd/infer/measure.h"
#include "fbd/tool/command.h"
#include "fbd/tool/field_options.h"
#include "fbd/tool/openmp_policy.h"

int main(int argc, char** argv) {
  fbd::tool::restart_with_passive_openmp(argv);
  fbd::tool::Command cmd(
      "fbd-measure",
      "Measure the distance of every impact in a recording from the delay between seeing and "
      "hearing it: the physics method needs no trained model; with --models the learned "
      "method (MAVNet and the depth regressor) runs beside it. No distance is known.");
  fbd::infer::MeasureConfig shown;
  fbd::tool::FieldOptions<fbd::infer::MeasureConfig> fields(
      cmd.app(), shown, [](auto v) { fbd::infer::visit_measure_fields(v); });
  std::string clip;
  cmd.app().add_option("clip", clip, "The recording (any clip FFmpeg reads)")->required();
  return cmd.run(argc, argv, [&] {
    fbd::infer::MeasureConfig config = fields.apply(fbd::infer::MeasureConfig{});
    config.clip = clip;
    const bool temperature_given = cmd.app().get_option("--temperature-c")->count() > 0;
    const fbd::infer::Measurement m = fbd::infer::measure(config, temperature_given);
    for (const std::string& note : m.notes) fbd::log::warn(note);
    std::cout << fbd::infer::measurement_table(m);
    if (!config.json.empty()) fbd::infer::write_measurement_json(config.json, m);
    if (!config.csv.empty()) fbd::infer::write_measurement_csv(config.csv, m);
  });
}
