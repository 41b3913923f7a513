#pragma once
// The run's state between epochs (and where a signal stopped it): network,
// optimizer, schedule and the metrics so far, in one file written under a
// temporary name and renamed. A rerun of the same command resumes from it and
// ends where an uninterrupted run ends.
#include <torch/nn/module.h>
#include <torch/optim/optimizer.h>

#include <filesystem>
#include <limits>
#include <string>
#include <vector>

#include "fbd/train/metric_sums.h"

namespace fbd::train {

struct TrainState {
  std::string fingerprint;   // train_config.h: resume_fingerprint()
  int epochs_done = 0;       // complete epochs
  int64_t batches_done = 0;  // of the epoch in progress, after a signal
  MetricSums partial;        // that epoch's training sums so far
  double partial_seconds = 0;
  double learning_rate = 0;
  double best_loss = std::numeric_limits<double>::infinity();
  int best_epoch = 0;
  int epochs_since_best = 0;
  int epochs_since_drop = 0;
  bool finished = false;
  std::string finish_reason;
  std::vector<std::string> columns;          // metrics.csv header
  std::vector<std::vector<double>> metrics;  // metrics.csv rows so far
};

void save_checkpoint(const std::filesystem::path& path, const torch::nn::Module& module,
                     const torch::optim::Optimizer& optimizer, const TrainState& state);

// Reads `path` into the three; throws fbd::Error (input) naming the file when
// it is not a checkpoint.
TrainState load_checkpoint(const std::filesystem::path& path, torch::nn::Module& module,
                           torch::optim::Optimizer& optimizer);

}  // namespace fbd::train
