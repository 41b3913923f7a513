#pragma once
// The option parser every fbd-* command shares (aubio-style: one library, many
// thin tools). It adds the common options (--config, --threads, --verbose,
// --quiet, --version), reads a TOML config whose keys are the long flag names,
// lets flags override the config, and maps errors to exit codes:
//   0 success, 2 bad input or usage, 1 internal failure.
#include <CLI/CLI.hpp>
#include <functional>
#include <string>

namespace fbd::tool {

struct CommonOptions {
  int threads = 0;  // 0: all cores
  bool verbose = false;
  bool quiet = false;
};

class Command {
 public:
  Command(const std::string& name, const std::string& description);

  CLI::App& app() { return app_; }
  const CommonOptions& common() const { return common_; }

  // Parses the command line (and the config file it names). Returns -1 when
  // the command should run, otherwise the exit code to return (help, version,
  // or a usage error already printed as "error: ...").
  int parse(int argc, const char* const* argv);

  // parse(), then applies threads and log level and runs `body`, printing
  // "error: <what>: <why>" for any failure. Returns the process exit code.
  int run(int argc, const char* const* argv, const std::function<void()>& body);

 private:
  // The exit code, or the end of the process where a library cannot be
  // torn down (see io::h5_store_left_open).
  static int finish(int code);

  CLI::App app_;
  CommonOptions common_;
};

// Prints "error: <message>" and returns the exit code for the current exception.
int report_current_exception();

}  // namespace fbd::tool
