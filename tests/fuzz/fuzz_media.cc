// Media metadata and decoding (io/media_reader.h). Container parsing is
// FFmpeg's; what we make of its answers is ours: time bases, durations, sample
// rates, edit lists and rotation tags must come out as sane numbers or a clean
// error, never a crash, a NaN timeline or a frame of the wrong size.
#include <cmath>

#include "fbd/io/media_reader.h"
#include "fuzz_input.h"

namespace {

void require(bool ok, const char* what) {
  if (!ok) fbd::fuzz::finding(what);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const auto path = fbd::fuzz::write_input(data, size, ".mp4");
  fbd::fuzz::expect_clean([&] {
    fbd::io::MediaReaderOptions options;
    options.decoder_threads = 1;
    fbd::io::MediaReader reader(path, options);
    const fbd::io::MediaInfo& info = reader.info();
    require(info.video.has_value(), "a reader without a video stream");
    const auto& v = *info.video;
    require(v.width > 0 && v.height > 0, "a video stream without a size");
    require(v.rotation_deg % 90 == 0 && v.rotation_deg >= 0 && v.rotation_deg < 360,
            "a rotation that is not 0, 90, 180 or 270");
    require(std::isfinite(v.start_time_s) && std::isfinite(v.duration_s) && v.duration_s >= 0,
            "a video start or duration that is not a finite time");
    require(std::isfinite(info.duration_s) && info.duration_s >= 0, "a bad clip duration");
    require(std::isfinite(info.time_mapping.video_scale) && info.time_mapping.video_scale > 0 &&
                std::isfinite(info.time_mapping.audio_scale) && info.time_mapping.audio_scale > 0,
            "a time mapping that is not a positive finite scale");
    if (info.audio) {
      require(info.audio->sample_rate_hz > 0 && info.audio->channels > 0,
              "an audio stream without a sample rate or channels");
      require(std::isfinite(info.audio->start_time_s) && std::isfinite(info.audio->duration_s),
              "an audio start or duration that is not a finite time");
    }
    for (double t : reader.frame_times_s())
      require(std::isfinite(t), "a frame time that is not finite");
    int frames = 0;
    reader.for_each_frame([&](fbd::io::VideoFrame& f) {
      require(std::isfinite(f.t_s), "a decoded frame time that is not finite");
      require(f.bgr.cols == v.width && f.bgr.rows == v.height,
              "a decoded frame whose size differs from the stream's");
      return ++frames < 4;
    });
    if (reader.has_audio()) {
      const fbd::io::AudioTrack a = reader.read_audio(8000, fbd::io::MediaReader::kStart, 1.0);
      require(a.sample_rate_hz == 8000 && std::isfinite(a.t_start_s), "a bad audio track");
    }
  });
  return 0;
}
