#pragma once
// Named tensors: one batch (or block of rows) of a task's data.
#include <ATen/core/Tensor.h>

#include <map>
#include <string>

namespace fbd::train {

using TensorMap = std::map<std::string, at::Tensor>;

}  // namespace fbd::train
