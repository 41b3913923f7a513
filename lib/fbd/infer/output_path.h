#pragma once
// The drawings' output files are checked before anything is decoded, so a
// wrong path fails at once with the file's name: a missing folder is made
// (as for --json), but one that is a file or not writable is refused.
#include <filesystem>
#include <string>
#include <vector>

namespace fbd::infer {

// Throws fbd::Error (input) naming `path` when its extension (any case) is
// not among `extensions` (".png") or its folder cannot hold it.
void check_output_path(const std::filesystem::path& path,
                       const std::vector<std::string>& extensions);

}  // namespace fbd::infer
