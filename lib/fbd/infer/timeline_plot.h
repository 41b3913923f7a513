#pragma once
// fbd-measure --plot: one picture a person can check a measurement on. On
// top the recording's waveform with every impact's contact and onset; then
// one panel per measured event on a time axis around it: the object's track
// (the image coordinate whose velocity the contact changes most), the paths
// fitted before and after the contact and where they meet, and under it the
// sound on the same axis, so the delay behind the depth is seen.
#include <filesystem>
#include <opencv2/core.hpp>

#include "fbd/infer/measure.h"
#include "fbd/io/media.h"

namespace fbd::infer {

// Colours (BGR) of the plot's elements, as its legend names them.
inline const cv::Scalar kPlotFitBefore{200, 110, 0};  // the path before the contact (blue)
inline const cv::Scalar kPlotFitAfter{0, 130, 240};   // the path after it (orange)
inline const cv::Scalar kPlotMeeting{170, 0, 170};    // where the two meet (magenta)
inline const cv::Scalar kPlotContact{40, 40, 220};    // the measured contact (red)
inline const cv::Scalar kPlotOnset{40, 150, 40};      // the sound's onset (green)

struct TimelinePlotOptions {
  int width_px = 1200;
  int max_panels = 12;  // events drawn; the rest are counted in the header
};

// The picture (CV_8UC3). `track` is the recording's audio (any rate).
cv::Mat draw_timeline_plot(const Measurement& m, const io::AudioTrack& track,
                           const TimelinePlotOptions& options = {});

// Reads the audio of m.clip, draws, and writes a PNG through a temporary
// name. Throws fbd::Error (input) naming `path` when it is not a .png or
// cannot be written.
void write_timeline_plot(const std::filesystem::path& path, const Measurement& m,
                         const TimelinePlotOptions& options = {});

}  // namespace fbd::infer
