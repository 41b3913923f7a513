#include "fbd/models/parameter_count.h"

namespace fbd::models {

int64_t parameter_count(const torch::nn::Module& module, bool trainable_only) {
  int64_t n = 0;
  for (const torch::Tensor& p : module.parameters(/*recurse=*/true))
    if (!trainable_only || p.requires_grad()) n += p.numel();
  return n;
}

}  // namespace fbd::models
