#pragma once
// The check that no model evaluation uses saw a test sequence.
#include <filesystem>
#include <set>
#include <string>

namespace fbd::eval {

// Throws fbd::Error (input) naming the model when it trained on or was
// selected with any of `test_sequences`.
void check_provenance(const std::filesystem::path& model,
                      const std::set<std::string>& test_sequences);

}  // namespace fbd::eval
