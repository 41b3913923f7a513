#pragma once
// One trainable task: its network, its rows of the store's training split,
// how a batch of rows becomes the network's input, and its loss and metrics.
// The trainer (trainer.h) runs any task the same way.
#include <torch/nn/module.h>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "fbd/train/metric_sums.h"
#include "fbd/train/task.h"
#include "fbd/train/tensor_map.h"
#include "fbd/train/train_config.h"
#include "fbd/train/training_store.h"

namespace fbd::train {

class TrainTask {
 public:
  virtual ~TrainTask() = default;
  virtual Task task() const = 0;
  virtual std::shared_ptr<torch::nn::Module> module() = 0;

  // The task's rows in the training split: their count and, per row, the
  // recording (clip id) it came from, for the validation carve.
  virtual const std::vector<std::string>& row_recordings() const = 0;
  // Raw rows [first, end) of that split (CPU tensors, first dimension the row).
  virtual TensorMap read_rows(int64_t first, int64_t end) const = 0;
  // Gathered raw rows → the step's tensors; augments with `seed` when asked.
  virtual TensorMap prepare(TensorMap rows, uint64_t seed, bool augment) const = 0;
  // Forward pass and loss on a prepared batch (already on the model's
  // device); adds the batch's metric sums.
  virtual at::Tensor loss(const TensorMap& batch, MetricSums& sums) = 0;

  // The metrics metrics.csv reports per epoch, in column order (loss first).
  virtual std::vector<std::string> metric_names() const = 0;
  virtual std::vector<double> metrics(const MetricSums& sums) const = 0;
  // The network's options as JSON, so a model file can be rebuilt without
  // the config that made it.
  virtual std::string model_options_json() const = 0;
};

// The task `config.task` names, built on `store` (checked for the task's
// groups). Seeds LibTorch with config.seed before making the network.
std::unique_ptr<TrainTask> make_task(const TrainConfig& config, const TrainingStore& store);

}  // namespace fbd::train
