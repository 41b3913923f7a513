// Audio files (io/audio_file.h) through libsndfile: whatever the header
// declares, the buffer must agree with itself.
#include <cmath>

#include "fbd/io/audio_file.h"
#include "fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const auto path = fbd::fuzz::write_input(data, size, ".wav");
  fbd::fuzz::expect_clean([&] {
    const fbd::io::AudioBuffer audio = fbd::io::read_audio_file(path);
    if (audio.sample_rate_hz <= 0) fbd::fuzz::finding("a buffer without a sample rate");
    if (audio.channels != 1) fbd::fuzz::finding("read_audio_file returned more than mono");
    for (float s : audio.samples)
      if (!std::isfinite(s)) fbd::fuzz::finding("a sample that is not finite");
  });
  return 0;
}
