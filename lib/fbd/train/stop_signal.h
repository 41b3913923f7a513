#pragma once
// SIGINT and SIGTERM ask a training run to stop at the next step, write a
// checkpoint and exit, instead of dying mid-write. A second signal while the
// checkpoint is written is ignored; SIGKILL needs no handling (the last
// checkpoint is complete by construction).
namespace fbd::train {

class StopSignal {
 public:
  StopSignal();   // installs the handlers
  ~StopSignal();  // restores the previous ones
  StopSignal(const StopSignal&) = delete;
  StopSignal& operator=(const StopSignal&) = delete;

  bool requested() const;
  int signal() const;                   // the signal received, 0 when none
  static void request(int signal = 2);  // as if the signal arrived (tests)
};

}  // namespace fbd::train
