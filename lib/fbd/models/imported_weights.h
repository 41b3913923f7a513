#pragma once
// Weights converted from another framework's release (Monodepth2's official
// files through scripts/convert_monodepth2.py): a dict written by Python's
// torch.save that LibTorch reads without Python, holding the network's
// tensors under this workbench's parameter names.
#include <torch/nn/module.h>

#include <cstdint>
#include <filesystem>
#include <map>
#include <string>

namespace fbd::models {

struct ImportedWeights {
  std::string format;  // e.g. "fbd-monodepth2-weights"
  int64_t version = 0;
  int64_t trained_height = 0, trained_width = 0;  // the release's input size; 0 unknown
  std::map<std::string, torch::Tensor> tensors;
};

// Throws fbd::Error (input) naming the file when it is missing, is not such a
// dict, or is of another format than `expected_format`.
ImportedWeights read_imported_weights(const std::filesystem::path& path,
                                      const std::string& expected_format);

// Copies the tensors into every parameter and buffer of `module`. All or
// nothing: a name the module lacks, a tensor the file lacks or a shape that
// differs throws fbd::Error (input) naming the file and the names, before
// anything is copied.
void load_imported_weights(const ImportedWeights& weights, torch::nn::Module& module,
                           const std::filesystem::path& path);

}  // namespace fbd::models
