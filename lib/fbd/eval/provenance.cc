#include "fbd/eval/provenance.h"

#include "fbd/core/error.h"
#include "fbd/train/model_file.h"

namespace fbd::eval {
namespace fs = std::filesystem;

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
