#include "fbd/train/train_task.h"

#include <torch/torch.h>

#include "fbd/train/tasks.h"

namespace fbd::train {

namespace {

template <typename T>
constexpr at::ScalarType scalar_type();
template <>
constexpr at::ScalarType scalar_type<uint8_t>() {
  return at::kByte;
}
template <>
constexpr at::ScalarType scalar_type<int16_t>() {
  return at::kShort;
}
template <>
constexpr at::ScalarType scalar_type<int32_t>() {
  return at::kInt;
}
template <>
constexpr at::ScalarType scalar_type<float>() {
  return at::kFloat;
}
template <>
constexpr at::ScalarType scalar_type<double>() {
  return at::kDouble;
}

}  // namespace

template <typename T>
at::Tensor read_rows_tensor(const TrainingStore& store, const std::string& path, int64_t first,
                            int64_t end) {
  io::Dims dims;
  std::vector<T> data = store.h5().read_rows<T>(path, static_cast<uint64_t>(first),
                                                static_cast<uint64_t>(end - first), &dims);
  std::vector<int64_t> shape(dims.begin(), dims.end());
  return torch::from_blob(data.data(), shape, scalar_type<T>()).clone();
}

template at::Tensor read_rows_tensor<uint8_t>(const TrainingStore&, const std::string&, int64_t,
                                              int64_t);
template at::Tensor read_rows_tensor<int16_t>(const TrainingStore&, const std::string&, int64_t,
                                              int64_t);
template at::Tensor read_rows_tensor<int32_t>(const TrainingStore&, const std::string&, int64_t,
                                              int64_t);
template at::Tensor read_rows_tensor<float>(const TrainingStore&, const std::string&, int64_t,
                                            int64_t);
template at::Tensor read_rows_tensor<double>(const TrainingStore&, const std::string&, int64_t,
                                             int64_t);

std::unique_ptr<TrainTask> make_task(const TrainConfig& config, const TrainingStore& store) {
  torch::manual_seed(static_cast<uint64_t>(config.seed));
  switch (parse_task(config.task)) {
    case Task::kAudio:
      return make_audio_task(config, store);
    case Task::kMavNet:
      return make_mavnet_task(config, store);
    case Task::kDepth:
      return make_depth_task(config, store);
    case Task::kMonodepth:
      return make_monodepth_task(config, store);
  }
  return nullptr;
}

}  // namespace fbd::train
