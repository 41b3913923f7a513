#include "fbd/core/log.h"

#include <atomic>
#include <cstdio>
#include <mutex>

#include "fbd/core/terminal.h"

namespace fbd::log {
namespace {
std::atomic<Level> g_level{Level::kInfo};
const char* prefix(Level level) {
  switch (level) {
    case Level::kDebug: return "debug: ";
    case Level::kInfo: return "";
    case Level::kWarn: return "warning: ";
    case Level::kError: return "error: ";
    default: return "";
  }
}
}  // namespace

void set_level(Level level) { g_level = level; }
Level level() { return g_level; }
bool enabled(Level level) { return level >= g_level.load() && g_level.load() != Level::kQuiet; }

void write(Level level, const std::string& message) {
  std::lock_guard<std::mutex> lock(terminal::mutex());
  terminal::clear_status_line();
  std::fprintf(stderr, "%s%s\n", prefix(level), message.c_str());
  terminal::redraw_status_line();
}

}  // namespace fbd::log
