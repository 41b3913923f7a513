#pragma once
// Parameter counts, for logs and the model table in docs.
#include <torch/nn.h>

#include <cstdint>

namespace fbd::models {

// Elements of all parameters (buffers such as batch-norm statistics excluded);
// with trainable_only, only those that require a gradient.
int64_t parameter_count(const torch::nn::Module& module, bool trainable_only = false);

}  // namespace fbd::models
