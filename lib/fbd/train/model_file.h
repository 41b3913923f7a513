#pragma once
// A trained network as one file (model.pt): its weights and what evaluation
// needs to trust it: the task, the network's options, the settings that
// trained it, the store it came from and every sequence it saw.
#include <torch/nn/module.h>

#include <filesystem>
#include <string>
#include <vector>

#include "fbd/train/task.h"
#include "fbd/train/training_store.h"

namespace fbd::train {

struct ModelInfo {
  Task task = Task::kAudio;
  std::string options_json;  // the network's options (model_options.h)
  std::string config_text;   // the fbd-train settings
  StoreProvenance store;
  std::vector<std::string> train_sequences;  // gradient steps
  std::vector<std::string> val_sequences;    // model selection
  int epoch = 0;                             // the epoch these weights ended
  double val_loss = 0;
  std::string tool;  // versions
};

// Written under a temporary name and renamed, so a killed run never leaves
// a half-written model.
void save_model(const std::filesystem::path& path, const torch::nn::Module& module,
                const ModelInfo& info);

// Throws fbd::Error (input) naming the file when it is not a model file.
ModelInfo read_model_info(const std::filesystem::path& path);

// Loads the weights into `module` (built from the file's options). Throws
// fbd::Error (input) when the file is of another task or does not fit.
void load_model_weights(const std::filesystem::path& path, torch::nn::Module& module,
                        Task expected);

}  // namespace fbd::train
