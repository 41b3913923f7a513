#pragma once
// The four things fbd-train can train, parsed from their names once.
#include <string>

namespace fbd::train {

enum class Task {
  kAudio,      // the audio encoder, pretrained as a classifier of the impact's material
  kMavNet,     // audio-visual correspondence: label + object mask
  kDepth,      // the depth regressor on the audio around the video contact time
  kMonodepth,  // the monocular baseline, fine-tuned on the LiDAR depth maps
};

Task parse_task(const std::string& name);  // throws fbd::Error (input) naming the choices
std::string to_string(Task task);

}  // namespace fbd::train
