#pragma once
// The trained models in a runs folder (one fbd-train run per subfolder, as
// scripts/train-quickstart.sh lays them out), for evaluation and measuring.
#include <filesystem>
#include <map>
#include <string>
#include <vector>

namespace fbd::infer {

struct ModelSet {
  std::filesystem::path mavnet;                        // empty when the folder holds none
  std::map<std::string, std::filesystem::path> depth;  // by variant (train::variant_name)
  std::filesystem::path monodepth;  // fbd-train monodepth; empty when the folder holds none
  // Every model found (the audio encoder MAVNet started from too).
  std::vector<std::filesystem::path> all;
};

// `dir` holds model.pt itself or subfolders that do. Where there are several
// MAVNet models, or several depth models of one variant, the subfolder named
// after the task (`mavnet`, `depth`) or the variant (`depth-indirect`) wins;
// otherwise it is an fbd::Error (input) naming them.
ModelSet find_models(const std::filesystem::path& dir);

}  // namespace fbd::infer
