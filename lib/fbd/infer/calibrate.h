#pragma once
// `fbd-measure calibrate`: the device's audio–video offset from recordings
// of impacts at a known distance, so the physics method needs no training
// data. Each impact's offset is the delay from its video contact to its
// sound's onset less the flight time d/v; the rig keeps their median and
// robust spread (1.4826 × the median absolute deviation), so one wrong
// contact among several impacts does not move it.
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "fbd/infer/measure.h"

namespace fbd::infer {

struct Calibration {
  double av_offset_s = 0;
  double av_offset_spread_s = 0;
  std::vector<double> offsets_s;   // one per impact used
  std::vector<std::string> notes;  // clips without an impact, and the like
  double speed_of_sound_mps = 0;
};

// Each clip with its known distance (metres, microphone to the impact).
// `base` gives the temperature, rig (for its cameras) and rates; the
// physics method at the clip's own rate is run. Throws fbd::Error (input)
// for a bad distance, an unreadable clip, or no impact in any clip.
Calibration calibrate_offset(const std::vector<std::pair<std::filesystem::path, double>>& clips,
                             const MeasureConfig& base, bool temperature_given);

// Writes the offset into `rig_path` (created when absent; its other keys kept).
void write_calibration(const std::filesystem::path& rig_path, const Calibration& c);

}  // namespace fbd::infer
