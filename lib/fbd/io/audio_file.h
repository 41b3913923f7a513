#pragma once
// Audio files through libsndfile: WAV/FLAC/OGG (anything libsndfile reads) in,
// WAV out. Samples are float in [-1, 1].
#include <filesystem>
#include <vector>

namespace fbd::io {

struct AudioBuffer {
  std::vector<float> samples;  // mono, or interleaved when channels > 1
  int sample_rate_hz = 0;
  int channels = 1;

  double duration_s() const {
    return sample_rate_hz > 0 && channels > 0
               ? static_cast<double>(samples.size()) / channels / sample_rate_hz
               : 0.0;
  }
};

// Reads a file as mono (channels averaged). Throws fbd::Error naming the file.
AudioBuffer read_audio_file(const std::filesystem::path& path);
// Writes 16-bit PCM WAV (or float WAV when `float32`), via a temporary file.
void write_wav(const std::filesystem::path& path, const AudioBuffer& audio, bool float32 = false);
// Linear-phase windowed-sinc resampling of a mono buffer to `rate_hz`.
AudioBuffer resample(const AudioBuffer& audio, int rate_hz);

}  // namespace fbd::io
