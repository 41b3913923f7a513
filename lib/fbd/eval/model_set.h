#pragma once
// The trained models an evaluation uses, found in a runs folder (one run per
// subfolder, as scripts/train-quickstart.sh lays them out), and the check
// that none of them saw a test sequence.
#include <filesystem>
#include <map>
#include <set>
#include <string>
#include <vector>

namespace fbd::eval {

struct ModelSet {
  std::filesystem::path mavnet;  // empty when the folder holds none
  std::map<std::string, std::filesystem::path> depth;  // by variant (train::variant_name)
  // Every model found (the audio encoder MAVNet started from too): each is
  // checked against the test split.
  std::vector<std::filesystem::path> all;
};

// `dir` holds model.pt itself or subfolders that do. Where there are several
// MAVNet models, or several depth models of one variant, the subfolder named
// after the task (`mavnet`, `depth`) or the variant (`depth-indirect`) wins;
// otherwise it is an fbd::Error (input) naming them.
ModelSet find_models(const std::filesystem::path& dir);

// Throws fbd::Error (input) naming the model when it trained on or was
// selected with any of `test_sequences`.
void check_provenance(const std::filesystem::path& model,
                      const std::set<std::string>& test_sequences);

}  // namespace fbd::eval
