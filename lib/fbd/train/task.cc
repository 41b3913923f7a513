#include "fbd/train/task.h"

#include "fbd/core/error.h"

namespace fbd::train {

Task parse_task(const std::string& name) {
  if (name == "audio") return Task::kAudio;
  if (name == "mavnet") return Task::kMavNet;
  if (name == "depth") return Task::kDepth;
  if (name == "monodepth") return Task::kMonodepth;
  throw_input_error("task", "'" + name + "' is not one of audio, mavnet, depth, monodepth");
}

std::string to_string(Task task) {
  switch (task) {
    case Task::kAudio:
      return "audio";
    case Task::kMavNet:
      return "mavnet";
    case Task::kDepth:
      return "depth";
    case Task::kMonodepth:
      return "monodepth";
  }
  return "?";
}

}  // namespace fbd::train
