#include "fbd/tool/command.h"

#include <cstdio>
#include <cstdlib>

#include "fbd/core/error.h"
#include "fbd/core/log.h"
#include "fbd/core/threads.h"
#include "fbd/io/h5_store.h"
#include "fbd/io/versions.h"
#include "fbd/tool/memory_policy.h"
#include "fbd/tool/non_negative.h"

namespace fbd::tool {

Command::Command(const std::string& name, const std::string& description)
    : app_(description, name) {
  retain_freed_memory();
  app_.option_defaults()->always_capture_default();
  app_.set_config("--config", "",
                  "TOML file of option values; its keys are the long flag names, "
                  "and flags given on the command line override it");
  app_.allow_config_extras(false);
  app_.set_version_flag("--version", io::version_line(),
                        "Print the version and the library versions");
  app_.add_option("--threads", common_.threads, "Worker threads (0: all cores)")
      ->check(non_negative());
  app_.add_flag("--verbose,-v", common_.verbose, "Log debug messages");
  app_.add_flag("--quiet,-q", common_.quiet, "Log warnings and errors only, no progress bars");
}

int Command::parse(int argc, const char* const* argv) {
  try {
    app_.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app_.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app_.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app_.exit(e);
  } catch (const CLI::ParseError& e) {
    std::fprintf(stderr, "error: %s\nRun with --help for the options.\n", e.what());
    return 2;
  }
  return -1;
}

int report_current_exception() {
  try {
    throw;
  } catch (const Error& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return e.exit_code();
  } catch (const std::bad_alloc&) {
    std::fprintf(stderr, "error: out of memory\n");
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: internal: %s\n", e.what());
    return 1;
  } catch (...) {
    std::fprintf(stderr, "error: internal: unknown failure\n");
    return 1;
  }
}

int Command::run(int argc, const char* const* argv, const std::function<void()>& body) {
  const int parsed = parse(argc, argv);
  if (parsed >= 0) return parsed;
  try {
    log::set_level(common_.quiet     ? log::Level::kWarn
                   : common_.verbose ? log::Level::kDebug
                                     : log::Level::kInfo);
    set_num_threads(common_.threads);
    body();
    return finish(0);
  } catch (...) {
    return finish(report_current_exception());
  }
}

int Command::finish(int code) {
  // An HDF5 file whose close failed stays open in the library, and its
  // teardown at exit would crash closing it again: every output of ours is
  // closed or removed by now, so end here without it.
  if (io::h5_store_left_open()) {
    std::fflush(nullptr);
    std::_Exit(code);
  }
  return code;
}

}  // namespace fbd::tool
