#pragma once
// fbd-train's loop, the same for every task: seeded validation carve by
// recording, Adam, a learning-rate drop on plateaus, early stopping, a
// checkpoint every epoch and on SIGINT/SIGTERM, metrics.csv and model.pt
// (the best epoch by validation loss) in the run folder.
#include <filesystem>
#include <string>

#include "fbd/train/train_config.h"

namespace fbd::train {

struct TrainResult {
  bool interrupted = false;  // a signal stopped it; the same command resumes
  int epochs_done = 0;
  int best_epoch = 0;
  double best_loss = 0;         // validation loss (training loss without validation)
  std::string finish_reason;    // "epochs", "early stop", ...
  std::filesystem::path model;  // model.pt
  // Seconds the training steps of this call spent waiting for the loader
  // thread (validation not counted): how far the data falls behind the math.
  double loader_wait_s = 0;
};

// Throws fbd::Error (input) for bad settings or input before any work starts.
TrainResult train(const TrainConfig& config);

// The run folder's files.
inline std::filesystem::path model_path(const std::filesystem::path& run) {
  return run / "model.pt";
}
inline std::filesystem::path checkpoint_path(const std::filesystem::path& run) {
  return run / "checkpoint.pt";
}
inline std::filesystem::path metrics_path(const std::filesystem::path& run) {
  return run / "metrics.csv";
}

}  // namespace fbd::train
