#include "fbd/eval/model_set.h"

#include <algorithm>
#include <map>
#include <vector>

#include "fbd/core/error.h"
#include "fbd/train/model_file.h"

namespace fbd::eval {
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
  std::map<train::Task, std::vector<fs::path>> by_task;
  for (const fs::path& f : files) by_task[train::read_model_info(f).task].push_back(f);
  auto pick = [&](train::Task task) -> fs::path {
    const auto it = by_task.find(task);
    if (it == by_task.end()) return {};
    if (it->second.size() == 1) return it->second.front();
    for (const fs::path& f : it->second)
      if (f.parent_path().filename() == train::to_string(task)) return f;
    std::string names;
    for (const fs::path& f : it->second) names += (names.empty() ? "" : ", ") + f.string();
    throw_input_error(dir.string(), "holds several " + train::to_string(task) + " models (" +
                                        names + ") and none in a folder named '" +
                                        train::to_string(task) + "'");
  };
  ModelSet m;
  m.all = files;
  m.mavnet = pick(train::Task::kMavNet);
  m.depth = pick(train::Task::kDepth);
  return m;
}

void check_provenance(const fs::path& model, const std::set<std::string>& test_sequences) {
  const train::ModelInfo info = train::read_model_info(model);
  auto check = [&](const std::vector<std::string>& seen, const char* how) {
    for (const std::string& s : seen)
      if (test_sequences.count(s))
        throw_input_error(model.string(), std::string("was ") + how + " test sequence '" + s +
                                              "' of this store; evaluate it on sequences it "
                                              "never saw");
  };
  check(info.train_sequences, "trained on");
  check(info.val_sequences, "selected on");
}

}  // namespace fbd::eval
