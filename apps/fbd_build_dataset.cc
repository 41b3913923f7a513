// fbd-build-dataset: recordings + Livox anchor scans → the HDF5 store (docs/formats.md).
#include "fbd/core/error.h"
#include "fbd/dataset/build_config.h"
#include "fbd/dataset/builder.h"
#include "fbd/tool/command.h"
#include "fbd/tool/field_options.h"

int main(int argc, char** argv) {
  fbd::tool::Command cmd("fbd-build-dataset",
                         "Build the training/evaluation store from a manifest of recordings and their "
                         "LiDAR anchor scans. 'fbd-build-dataset merge ...' joins shards built with --shard.");
  fbd::tool::FieldOptions<fbd::dataset::BuildConfig> fields(
      cmd.app(), fbd::dataset::BuildConfig{}, [](auto v) { fbd::dataset::visit_build_fields(v); });
  cmd.app().get_option("--manifest")->required();
  cmd.app().get_option("--out")->required();
  cmd.app().fallthrough();
  CLI::App* merge = cmd.app().add_subcommand("merge", "Assemble store.h5 from the part files of all shards");
  return cmd.run(argc, argv, [&] {
    const auto config = fields.apply(fbd::dataset::BuildConfig{});
    const auto summary = fbd::dataset::build_dataset(config, merge->parsed());
    if (!summary.failed.empty() && !config.keep_going)
      throw fbd::Error(fbd::ErrorKind::kInput, config.manifest.string(),
                       std::to_string(summary.failed.size()) +
                           " clip(s) failed (see report.md; --keep-going exits 0 anyway)");
  });
}
