#pragma once
// Encoding of clips: H.264 (libx264) video with AAC, PCM or ALAC audio in MOV
// or MP4 (chosen by the file extension). Used by the simulator and for
// annotated overlay videos. The file appears under its final name only when
// finish() succeeds.
#include <filesystem>
#include <map>
#include <memory>
#include <opencv2/core.hpp>
#include <string>

#include "fbd/core/time_base.h"

namespace fbd::io {

enum class AudioCodec { kNone, kAac, kPcm, kAlac };
AudioCodec parse_audio_codec(const std::string& name);  // "aac", "pcm", "alac", "none"
std::string to_string(AudioCodec codec);

struct MediaWriterConfig {
  int width = 1280;
  int height = 720;
  Rational frame_rate{240, 1};  // nominal rate; frames may carry their own times
  int crf = 20;                 // quality when bitrate_bps is 0
  int64_t bitrate_bps = 0;      // e.g. 30 Mb/s for a phone's 720p slow motion
  std::string preset = "veryfast";
  int gop_frames = 0;  // 0: one second of frames
  AudioCodec audio_codec = AudioCodec::kAac;
  int sample_rate_hz = 48000;
  int64_t audio_bitrate_bps = 192000;
  int rotation_deg = 0;  // clockwise rotation a player should apply
  std::map<std::string, std::string> metadata;  // container tags
  int encoder_threads = 0;                      // 0: fbd::num_threads()
};

class MediaWriter {
 public:
  MediaWriter(const std::filesystem::path& path, const MediaWriterConfig& config);
  ~MediaWriter();  // discards an unfinished file
  MediaWriter(const MediaWriter&) = delete;
  MediaWriter& operator=(const MediaWriter&) = delete;

  // Next frame at n / frame_rate (BGR, CV_8UC3, the configured size).
  void write_frame(const cv::Mat& bgr);
  // Frame at an explicit presentation time (variable frame rate); times must increase.
  void write_frame(const cv::Mat& bgr, double t_s);
  // Mono samples appended to the audio track, which starts at t = 0.
  void write_audio(const float* samples, size_t count);
  void finish();

  int64_t frames_written() const;

 private:
  struct State;
  std::unique_ptr<State> state_;
};

}  // namespace fbd::io
