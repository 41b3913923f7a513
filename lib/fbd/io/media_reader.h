#pragma once
// Decoding of phone recordings with FFmpeg's libraries. Frames come with their
// real presentation times (variable frame rate kept as is), audio is resampled
// and mixed to mono on the same timeline, rotation metadata is applied, and
// slow-motion files whose timeline is slowed for playback are mapped back to
// capture time.
#include <functional>
#include <limits>
#include <memory>

#include "fbd/io/media.h"

namespace fbd::io {

struct MediaReaderOptions {
  bool apply_rotation = true;
  // Honour a capture-rate tag (com.android.capture.fps) to map a slowed
  // playback timeline back to real time.
  bool map_capture_rate = true;
  int decoder_threads = 0;  // 0: fbd::num_threads()
};

class MediaReader {
 public:
  static constexpr double kStart = -std::numeric_limits<double>::infinity();
  static constexpr double kEnd = std::numeric_limits<double>::infinity();

  // Opens and probes the file; throws fbd::Error (input) naming it when it is
  // missing, not a media file, truncated beyond use, or has no video stream.
  explicit MediaReader(const std::filesystem::path& path, MediaReaderOptions options = {});
  ~MediaReader();
  MediaReader(const MediaReader&) = delete;
  MediaReader& operator=(const MediaReader&) = delete;

  const MediaInfo& info() const;
  bool has_audio() const { return info().audio.has_value(); }

  // Presentation times of all frames from the packets alone (no decoding).
  std::vector<double> frame_times_s();

  // What a visitor does with the frames: looks at each and lets it go (its
  // memory is reused for the next), or keeps every one (a window of frames:
  // they come from blocks of huge pages, `io/mapped_memory.h`).
  enum class FrameUse { kVisited, kKept };

  // Calls `visit` for each frame with t in [t0_s, t1_s], in presentation order.
  // Seeks to the window first, so short windows decode only what they need.
  // Returning false from `visit` stops early.
  void for_each_frame(const std::function<bool(VideoFrame&)>& visit, double t0_s = kStart,
                      double t1_s = kEnd, FrameUse use = FrameUse::kVisited);
  std::vector<VideoFrame> read_video(double t0_s = kStart, double t1_s = kEnd);

  // Audio resampled to `sample_rate_hz`, mono, covering [t0_s, t1_s] (clipped to
  // the track). Throws fbd::Error (input) when the file has no audio stream.
  AudioTrack read_audio(int sample_rate_hz = 48000, double t0_s = kStart, double t1_s = kEnd);

 private:
  struct State;
  std::unique_ptr<State> state_;
};

// Shorthand for probing only.
MediaInfo probe_media(const std::filesystem::path& path, MediaReaderOptions options = {});

}  // namespace fbd::io
