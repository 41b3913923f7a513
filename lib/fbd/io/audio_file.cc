#include "fbd/io/audio_file.h"

#include <sndfile.h>

#include <cmath>

#include "fbd/core/atomic_file.h"
#include "fbd/core/error.h"

namespace fbd::io {
namespace fs = std::filesystem;

AudioBuffer read_audio_file(const fs::path& path) {
  if (!fs::exists(path)) throw_input_error(path.string(), "no such file");
  SF_INFO info{};
  SNDFILE* file = sf_open(path.c_str(), SFM_READ, &info);
  if (!file) throw_input_error(path.string(), std::string("cannot read audio: ") + sf_strerror(nullptr));
  if (info.channels <= 0 || info.samplerate <= 0) {
    sf_close(file);
    throw_input_error(path.string(), "audio file has no channels or no sample rate");
  }
  std::vector<float> interleaved(static_cast<size_t>(info.frames) * info.channels);
  const sf_count_t got = sf_readf_float(file, interleaved.data(), info.frames);
  sf_close(file);
  AudioBuffer out;
  out.sample_rate_hz = info.samplerate;
  out.channels = 1;
  out.samples.resize(static_cast<size_t>(got));
  for (sf_count_t i = 0; i < got; ++i) {
    float s = 0;
    for (int c = 0; c < info.channels; ++c) s += interleaved[static_cast<size_t>(i * info.channels + c)];
    out.samples[static_cast<size_t>(i)] = s / static_cast<float>(info.channels);
  }
  if (out.samples.empty()) throw_input_error(path.string(), "audio file has no samples");
  return out;
}

void write_wav(const fs::path& path, const AudioBuffer& audio, bool float32) {
  if (audio.sample_rate_hz <= 0 || audio.channels <= 0)
    throw_internal_error(path.string(), "cannot write audio without a sample rate");
  AtomicFile file(path);
  SF_INFO info{};
  info.samplerate = audio.sample_rate_hz;
  info.channels = audio.channels;
  info.format = SF_FORMAT_WAV | (float32 ? SF_FORMAT_FLOAT : SF_FORMAT_PCM_16);
  SNDFILE* out = sf_open(file.temp_path().c_str(), SFM_WRITE, &info);
  if (!out) throw_input_error(path.string(), std::string("cannot write audio: ") + sf_strerror(nullptr));
  // Clip rather than wrap when converting to 16-bit.
  sf_command(out, SFC_SET_CLIPPING, nullptr, SF_TRUE);
  const sf_count_t frames = static_cast<sf_count_t>(audio.samples.size() / audio.channels);
  const sf_count_t written = sf_writef_float(out, audio.samples.data(), frames);
  sf_close(out);
  if (written != frames) throw_internal_error(path.string(), "short write");
  file.commit();
}

AudioBuffer resample(const AudioBuffer& audio, int rate_hz) {
  if (audio.channels != 1) throw_internal_error("resample", "expects mono audio");
  if (rate_hz <= 0) throw_internal_error("resample", "target rate must be positive");
  if (audio.sample_rate_hz == rate_hz) return audio;
  const double ratio = static_cast<double>(rate_hz) / audio.sample_rate_hz;
  // Cut-off below the lower of the two Nyquist rates; Blackman-windowed sinc.
  const double cutoff = std::min(1.0, ratio) * 0.95;
  constexpr int kHalfTaps = 24;
  const double half_width = kHalfTaps / std::min(1.0, ratio);
  const size_t n_out = static_cast<size_t>(std::floor(audio.samples.size() * ratio));
  AudioBuffer out;
  out.sample_rate_hz = rate_hz;
  out.samples.resize(n_out);
  const auto n_in = static_cast<int64_t>(audio.samples.size());
  for (size_t j = 0; j < n_out; ++j) {
    const double center = static_cast<double>(j) / ratio;
    const auto lo = static_cast<int64_t>(std::ceil(center - half_width));
    const auto hi = static_cast<int64_t>(std::floor(center + half_width));
    double acc = 0;
    for (int64_t i = std::max<int64_t>(lo, 0); i <= std::min(hi, n_in - 1); ++i) {
      const double x = static_cast<double>(i) - center;
      const double arg = M_PI * x * cutoff;
      const double sinc = std::abs(x) < 1e-12 ? 1.0 : std::sin(arg) / arg;
      const double w = 0.42 + 0.5 * std::cos(M_PI * x / half_width) +
                       0.08 * std::cos(2 * M_PI * x / half_width);
      acc += audio.samples[static_cast<size_t>(i)] * sinc * w * cutoff;
    }
    out.samples[j] = static_cast<float>(acc);
  }
  return out;
}

}  // namespace fbd::io
