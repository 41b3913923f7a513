#include "fbd/core/terminal.h"

#include <unistd.h>

#include <cstdio>

namespace fbd::terminal {
namespace {
std::string g_status;
bool g_drawn = false;
}  // namespace

bool stderr_is_tty() {
  static const bool tty = isatty(STDERR_FILENO) == 1;
  return tty;
}

std::mutex& mutex() {
  static std::mutex m;
  return m;
}

void set_status_line(const std::string& line) {
  g_status = line;
  redraw_status_line();
}

void clear_status_line() {
  if (g_drawn) {
    std::fputs("\r\033[2K", stderr);
    g_drawn = false;
  }
}

void redraw_status_line() {
  if (g_status.empty() || !stderr_is_tty()) return;
  std::fprintf(stderr, "\r\033[2K%s", g_status.c_str());
  std::fflush(stderr);
  g_drawn = true;
}

}  // namespace fbd::terminal
