#include "fbd/infer/model_folder.h"

#include <algorithm>

#include "fbd/core/error.h"
#include "fbd/train/depth_model.h"
#include "fbd/train/model_file.h"

namespace fbd::infer {
namespace fs = std::filesystem;

ModelSet find_models(const fs::path& dir) {
  if (!fs::is_directory(dir)) throw_input_error(dir.string(), "is not a folder of trained models");
  std::vector<fs::path> files;
  if (fs::exists(dir / "model.pt")) files.push_back(dir / "model.pt");
  std::vector<fs::path> subdirs;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.is_directory() && fs::exists(e.path() / "model.pt")) subdirs.push_back(e.path());
  std::sort(subdirs.begin(), subdirs.end());
  for (const fs::path& d : subdirs) files.push_back(d / "model.pt");
  // Depth models are told apart by what they learned.
  std::map<std::string, std::vector<fs::path>> by_role;
  for (const fs::path& f : files) {
    const train::ModelInfo info = train::read_model_info(f);
    std::string role = train::to_string(info.task);
    if (info.task == train::Task::kDepth)
      role += ":" + train::variant_name(train::depth_model_options_from_json(info.options_json));
    by_role[role].push_back(f);
  }
  auto pick = [&](const std::string& role, const std::vector<std::string>& folders) -> fs::path {
    const std::vector<fs::path>& found = by_role[role];
    if (found.empty()) return {};
    if (found.size() == 1) return found.front();
    for (const std::string& name : folders)
      for (const fs::path& f : found)
        if (f.parent_path().filename() == name) return f;
    std::string names;
    for (const fs::path& f : found) names += (names.empty() ? "" : ", ") + f.string();
    throw_input_error(dir.string(), "holds several models for " + role + " (" + names +
                                        ") and none in a folder named '" + folders.front() + "'");
  };
  ModelSet m;
  m.all = files;
  m.mavnet = pick("mavnet", {"mavnet"});
  m.monodepth = pick("monodepth", {"monodepth"});
  for (const auto& [role, found] : by_role) {
    if (role.rfind("depth:", 0) != 0) continue;
    const std::string variant = role.substr(6);
    std::vector<std::string> folders{"depth-" + variant};
    if (variant == "direct") folders.push_back("depth");
    m.depth[variant] = pick(role, folders);
  }
  return m;
}

}  // namespace fbd::infer
