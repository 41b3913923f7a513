#include "fbd/infer/output_path.h"

#include <unistd.h>

#include <algorithm>
#include <cctype>

#include "fbd/core/error.h"

namespace fbd::infer {
namespace fs = std::filesystem;

void check_output_path(const fs::path& path, const std::vector<std::string>& extensions) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return std::tolower(c); });
  if (std::find(extensions.begin(), extensions.end(), ext) == extensions.end()) {
    std::string valid;
    for (size_t i = 0; i < extensions.size(); ++i)
      valid += (i == 0 ? "" : i + 1 == extensions.size() ? " or " : ", ") + extensions[i];
    throw_input_error(path.string(), "give a name ending in " + valid);
  }
  if (fs::is_directory(path)) throw_input_error(path.string(), "is a folder");
  // The nearest folder that exists is where the missing ones would be made.
  fs::path folder = path.parent_path().empty() ? fs::path(".") : path.parent_path();
  while (!fs::exists(folder) && folder.has_parent_path() && folder.parent_path() != folder)
    folder = folder.parent_path();
  if (fs::exists(folder) && !fs::is_directory(folder))
    throw_input_error(path.string(), "cannot be written: " + folder.string() + " is not a folder");
  if (fs::is_directory(folder) && ::access(folder.c_str(), W_OK) != 0)
    throw_input_error(path.string(),
                      "cannot be written: the folder " + folder.string() + " is not writable");
}

}  // namespace fbd::infer
