#pragma once
// The shared stderr terminal: log lines and the progress bar take turns on it,
// so a log line never lands in the middle of a bar.
#include <mutex>
#include <string>

namespace fbd::terminal {

bool stderr_is_tty();
std::mutex& mutex();
// The current status line (a progress bar). Callers hold mutex().
void set_status_line(const std::string& line);
void clear_status_line();
void redraw_status_line();

}  // namespace fbd::terminal
