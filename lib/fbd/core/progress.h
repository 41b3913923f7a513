#pragma once
// Progress over a loop of known length (clips, frames, batches, epochs).
// On a terminal it draws a bar with rate and ETA; otherwise (CI, pipes, files)
// it writes a log line every `log_interval_s` and one at the end.
#include <atomic>
#include <chrono>
#include <cstdint>
#include <mutex>
#include <string>

namespace fbd {

class Progress {
 public:
  Progress(std::string label, int64_t total, std::string unit = "items",
           double log_interval_s = 10.0);
  ~Progress();
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;

  // Thread-safe; cheap when nothing needs drawing.
  void advance(int64_t n = 1);
  // Ends the bar with a summary line (called by the destructor if not before).
  void finish();

  int64_t count() const { return count_.load(); }
  // "12/100 clips, 3.2 clips/s, ETA 0:27" for the current state.
  std::string status() const;

  // Public for tests: human formatting of a duration in seconds ("1:02:03", "0:27").
  static std::string format_duration(double seconds);

 private:
  double elapsed_s() const;
  void render(bool final);

  std::string label_;
  std::string unit_;
  int64_t total_;
  double log_interval_s_;
  std::atomic<int64_t> count_{0};
  std::chrono::steady_clock::time_point start_;
  std::mutex mutex_;
  double last_draw_s_ = -1.0;
  bool finished_ = false;
};

}  // namespace fbd
