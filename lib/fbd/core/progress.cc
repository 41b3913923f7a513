#include "fbd/core/progress.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "fbd/core/log.h"
#include "fbd/core/terminal.h"

namespace fbd {

Progress::Progress(std::string label, int64_t total, std::string unit, double log_interval_s)
    : label_(std::move(label)),
      unit_(std::move(unit)),
      total_(std::max<int64_t>(total, 0)),
      log_interval_s_(log_interval_s),
      start_(std::chrono::steady_clock::now()) {}

Progress::~Progress() { finish(); }

double Progress::elapsed_s() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
}

std::string Progress::format_duration(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0) return "?";
  auto s = static_cast<int64_t>(std::llround(seconds));
  char buf[32];
  if (s >= 3600) {
    std::snprintf(buf, sizeof buf, "%lld:%02lld:%02lld", static_cast<long long>(s / 3600),
                  static_cast<long long>((s / 60) % 60), static_cast<long long>(s % 60));
  } else {
    std::snprintf(buf, sizeof buf, "%lld:%02lld", static_cast<long long>(s / 60),
                  static_cast<long long>(s % 60));
  }
  return buf;
}

std::string Progress::status() const {
  const int64_t n = count_.load();
  const double t = elapsed_s();
  const double rate = t > 0 ? n / t : 0.0;
  char buf[160];
  std::snprintf(buf, sizeof buf, "%lld/%lld %s, %.1f %s/s", static_cast<long long>(n),
                static_cast<long long>(total_), unit_.c_str(), rate, unit_.c_str());
  std::string out = buf;
  if (n < total_ && rate > 0) out += ", ETA " + format_duration((total_ - n) / rate);
  if (n >= total_) out += ", took " + format_duration(t);
  return out;
}

void Progress::advance(int64_t n) {
  count_ += n;
  if (!log::enabled(log::Level::kInfo)) return;
  const double t = elapsed_s();
  const double min_gap = terminal::stderr_is_tty() ? 0.1 : log_interval_s_;
  if (t - last_draw_s_ < min_gap && count_.load() < total_) return;
  std::lock_guard<std::mutex> lock(mutex_);
  if (t - last_draw_s_ < min_gap && count_.load() < total_) return;
  last_draw_s_ = t;
  if (terminal::stderr_is_tty() || count_.load() < total_) render(false);
}

void Progress::render(bool final) {
  const int64_t n = std::min(count_.load(), total_);
  if (terminal::stderr_is_tty()) {
    constexpr int kWidth = 24;
    const int filled = total_ > 0 ? static_cast<int>(kWidth * n / total_) : kWidth;
    std::string bar = label_ + " [" + std::string(filled, '#') + std::string(kWidth - filled, '.') +
                      "] " + status();
    std::lock_guard<std::mutex> lock(terminal::mutex());
    if (final) {
      terminal::set_status_line("");
      terminal::clear_status_line();
      std::fprintf(stderr, "%s\n", bar.c_str());
    } else {
      terminal::set_status_line(bar);
    }
  } else {
    log::info(label_, ": ", status());
  }
}

void Progress::finish() {
  std::lock_guard<std::mutex> lock(mutex_);
  if (finished_) return;
  finished_ = true;
  if (log::enabled(log::Level::kInfo)) render(true);
}

}  // namespace fbd
