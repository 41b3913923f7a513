#pragma once
// fbd-eval: a store's test recordings through the inference pipeline, every
// experiment's per-event rows, summary and table. Nothing the pipeline runs
// reads a distance or the store's video times; the test split is checked
// against what the models saw before any work starts.
#include <filesystem>
#include <string>
#include <vector>

namespace fbd::eval {

struct EvalConfig {
  std::filesystem::path data;           // store.h5 or its folder
  std::filesystem::path models;         // a runs folder (fbd-train outputs)
  std::vector<std::string> experiment;  // experiment files
  std::filesystem::path out;            // one experiment: its files; several: a folder each
  std::filesystem::path manifest;       // where the recordings are; empty: the store's
  double max_distance_m = 80;           // the contact prior's bound: no distance is known
  double pair_threshold = 0.5;          // MAVNet: a frame pairs with the sound above this
  int max_clips = 0;                    // evaluate only the first N test recordings (0: all)
  // The method `monocular`: any depth network exported to TorchScript
  // (docs/evaluation.md), fed and read as these say.
  std::filesystem::path baseline_model;
  std::string baseline_output = "metric";  // metric, relative or inverse (depth)
  int baseline_input_width = 0;            // 0: the frame's, rounded to the multiple
  int baseline_input_height = 0;
  int baseline_multiple_of = 14;  // the network's stride: 14 for ViTs, 32 for most CNNs
  std::vector<double> baseline_mean = {0.485, 0.456, 0.406};  // of RGB in [0, 1]
  std::vector<double> baseline_std = {0.229, 0.224, 0.225};
};

template <typename Visitor>
void visit_eval_fields(Visitor&& v) {
  v("data", &EvalConfig::data, "The store (store.h5 or its folder) whose test split is evaluated");
  v("models", &EvalConfig::models,
    "Folder of trained runs (fbd-train outputs: mavnet/, depth/, audio/, monodepth/)");
  v("experiment", &EvalConfig::experiment, "Experiment files (experiments/*.toml); repeatable");
  v("out", &EvalConfig::out,
    "Output folder (per_event.csv, summary.csv, table.md; a subfolder per experiment when "
    "several)");
  v("manifest", &EvalConfig::manifest,
    "Manifest of the recordings when they moved since the store was built (default: the store's)");
  v("max_distance_m", &EvalConfig::max_distance_m,
    "Largest plausible distance: bounds how long before its sound a contact can lie");
  v("pair_threshold", &EvalConfig::pair_threshold,
    "MAVNet: probability above which a frame is paired with the impact sound");
  v("max_clips", &EvalConfig::max_clips, "Evaluate only the first N test recordings (0: all)");
  v("baseline_model", &EvalConfig::baseline_model,
    "Method 'monocular': a monocular depth network exported to TorchScript");
  v("baseline_output", &EvalConfig::baseline_output,
    "What that network outputs: metric, relative or inverse (depth)");
  v("baseline_input_width", &EvalConfig::baseline_input_width,
    "Its input width (0: the frame's, rounded to --baseline-multiple-of)");
  v("baseline_input_height", &EvalConfig::baseline_input_height,
    "Its input height (0: the frame's, rounded to --baseline-multiple-of)");
  v("baseline_multiple_of", &EvalConfig::baseline_multiple_of,
    "Its stride: input sides are multiples of it (14 for ViTs, 32 for most CNNs)");
  v("baseline_mean", &EvalConfig::baseline_mean,
    "Its input normalisation: mean of R, G, B in [0, 1]");
  v("baseline_std", &EvalConfig::baseline_std, "Its input normalisation: std of R, G, B");
}

struct EvalOutcome {
  int recordings = 0;
  int failed = 0;  // recordings that could not be read
  int rows = 0;
  double seconds = 0;
};

// Throws fbd::Error (input) for bad settings, experiment files, stores or
// models before any recording is read; a recording that cannot be read is
// reported (`error: <file>: <why>`) and counted, and the others still run.
EvalOutcome evaluate(const EvalConfig& config);

}  // namespace fbd::eval
