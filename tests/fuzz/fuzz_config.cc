// The TOML files a user hands the commands: --config files of every fbd-*
// command (fbd::tool::Command over CLI11's config reader, with options of each
// kind the commands declare), experiment files (eval/experiment.h) and the
// build settings a store carries (dataset/chain_settings.h). The first byte
// picks the reader.
#include <fcntl.h>
#include <unistd.h>

#include <string>
#include <vector>

#include "fbd/dataset/chain_settings.h"
#include "fbd/eval/experiment.h"
#include "fbd/tool/command.h"
#include "fuzz_input.h"

namespace {

// The method names of eval/methods.cc (linking it would bring the networks).
const std::vector<std::string> kMethods = {"fbdepth",
                                           "fbdepth-automatic-masks",
                                           "physics",
                                           "oracle",
                                           "indirect-automatic-masks",
                                           "no-highlight-automatic-masks",
                                           "monodepth2",
                                           "monocular",
                                           "physics-study-timing",
                                           "physics-centroid-track",
                                           "physics-linear-fit",
                                           "physics-quadratic-fit",
                                           "physics-farneback-flow",
                                           "physics-no-rolling-shutter",
                                           "physics-truth-masks"};

// Command::parse prints usage errors itself; keep them out of libFuzzer's log.
struct QuietStderr {
  int saved = ::dup(2);
  QuietStderr() {
    const int null = ::open("/dev/null", O_WRONLY);
    ::dup2(null, 2);
    ::close(null);
  }
  ~QuietStderr() {
    ::dup2(saved, 2);
    ::close(saved);
  }
};

void read_command_config(const std::string& path) {
  fbd::tool::Command cmd("fbd-fuzz", "fuzzed --config");
  std::string out = "out", method = "fbdepth";
  int batch = 8, seed = 1;
  double rate = 1e-3;
  uint64_t clips = 4;
  bool flag = false;
  std::vector<double> bands{10, 30};
  std::vector<int> fps{30, 240};
  std::vector<std::string> names;
  auto& app = cmd.app();
  app.add_option("--out", out);
  app.add_option("--method", method)->check(CLI::IsMember({"fbdepth", "mono"}));
  app.add_option("--batch", batch)->check(CLI::PositiveNumber);
  app.add_option("--seed", seed);
  app.add_option("--learning-rate", rate)->check(CLI::PositiveNumber);
  app.add_option("--clips", clips);
  app.add_flag("--flag", flag);
  app.add_option("--distance-bands-m", bands);
  app.add_option("--fps", fps);
  app.add_option("--names", names);
  const std::string config = "--config";
  const char* argv[] = {"fbd-fuzz", config.c_str(), path.c_str()};
  QuietStderr quiet;
  cmd.parse(3, argv);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  const auto path = fbd::fuzz::write_input(data + 1, size - 1, ".toml");
  fbd::fuzz::expect_clean([&] {
    switch (data[0] % 3) {
      case 0:
        read_command_config(path.string());
        break;
      case 1:
        fbd::eval::read_experiment(path, kMethods);
        break;
      default:
        fbd::dataset::read_build_config(std::string(data + 1, data + size), path.string());
    }
  });
  return 0;
}
