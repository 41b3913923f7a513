#pragma once
// The factories behind make_task (train_task.h), one per task file.
#include <memory>

#include "fbd/train/train_task.h"

namespace fbd::train {

std::unique_ptr<TrainTask> make_audio_task(const TrainConfig& config, const TrainingStore& store);
std::unique_ptr<TrainTask> make_mavnet_task(const TrainConfig& config, const TrainingStore& store);
std::unique_ptr<TrainTask> make_depth_task(const TrainConfig& config, const TrainingStore& store);
std::unique_ptr<TrainTask> make_monodepth_task(const TrainConfig& config,
                                               const TrainingStore& store);

// Reads [first, end) rows of a dataset of the store as a CPU tensor of `dtype`.
template <typename T>
at::Tensor read_rows_tensor(const TrainingStore& store, const std::string& path, int64_t first,
                            int64_t end);

}  // namespace fbd::train
