#pragma once
// What a recording holds: video frames with their exact presentation times and
// an audio track on the same timeline. Times are seconds on the clip's own
// timeline (the container's presentation time, edit lists applied), mapped to
// real capture time for slow-motion files that play back slower than captured.
#include <cstdint>
#include <filesystem>
#include <map>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "fbd/core/time_base.h"

namespace fbd::io {

struct VideoStreamInfo {
  int width = 0;   // after rotation is applied
  int height = 0;  // after rotation is applied
  int coded_width = 0;
  int coded_height = 0;
  int rotation_deg = 0;  // clockwise rotation applied to decoded frames: 0, 90, 180, 270
  Rational time_base;
  Rational nominal_frame_rate;  // the container's average rate, file timeline
  std::string codec;
  int64_t frame_count = 0;  // as declared by the container; 0 when unknown
  double start_time_s = 0;  // real time
  double duration_s = 0;    // real time
};

struct AudioStreamInfo {
  int sample_rate_hz = 0;
  int channels = 0;
  std::string codec;
  double start_time_s = 0;
  double duration_s = 0;
};

// How file time maps to real capture time.
struct TimeMapping {
  double video_scale = 1.0;  // real seconds per file second for video timestamps
  double audio_scale = 1.0;  // same for audio
  double capture_fps = 0.0;  // from a capture-rate tag, 0 when absent
  std::string description;   // one line for the log and the build report
};

struct MediaInfo {
  std::filesystem::path path;
  std::string container;
  std::optional<VideoStreamInfo> video;
  std::optional<AudioStreamInfo> audio;
  double duration_s = 0;
  std::map<std::string, std::string> metadata;  // container and stream tags
  TimeMapping time_mapping;
};

struct VideoFrame {
  cv::Mat bgr;        // CV_8UC3, rotation applied
  double t_s = 0;     // presentation time, real capture time
  int64_t pts = 0;    // raw pts in the stream time base
  int64_t index = 0;  // position in presentation order within the decoded range
  // The encoder predicted this picture from pictures on both sides of it (a
  // B-frame of a stream that reorders): between those two references its
  // pixels are partly an interpolation of theirs.
  bool bidirectional = false;
};

struct AudioTrack {
  std::vector<float> samples;  // mono mix
  int sample_rate_hz = 0;
  double t_start_s = 0;  // time of samples[0] on the clip timeline

  double time_of_sample_s(int64_t i) const { return sample_time_s(i, sample_rate_hz, t_start_s); }
  int64_t sample_at(double t_s) const { return sample_index(t_s, sample_rate_hz, t_start_s); }
  double duration_s() const {
    return sample_rate_hz > 0 ? static_cast<double>(samples.size()) / sample_rate_hz : 0.0;
  }
};

}  // namespace fbd::io
