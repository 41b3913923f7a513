#include "fbd/train/stop_signal.h"

#include <atomic>
#include <csignal>

namespace fbd::train {

namespace {

std::atomic<int> g_signal{0};
struct sigaction g_previous_int, g_previous_term;

void on_signal(int s) {
  g_signal.store(s);
}

}  // namespace

StopSignal::StopSignal() {
  g_signal.store(0);
  struct sigaction action {};
  action.sa_handler = on_signal;
  sigemptyset(&action.sa_mask);
  sigaction(SIGINT, &action, &g_previous_int);
  sigaction(SIGTERM, &action, &g_previous_term);
}

StopSignal::~StopSignal() {
  sigaction(SIGINT, &g_previous_int, nullptr);
  sigaction(SIGTERM, &g_previous_term, nullptr);
}

bool StopSignal::requested() const {
  return g_signal.load() != 0;
}
int StopSignal::signal() const {
  return g_signal.load();
}
void StopSignal::request(int s) {
  g_signal.store(s);
}

}  // namespace fbd::train
