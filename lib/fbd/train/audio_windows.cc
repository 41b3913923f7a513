#include "fbd/train/audio_windows.h"

#include <ATen/ATen.h>
#include <ATen/CPUGeneratorImpl.h>

#include <algorithm>
#include <cmath>

#include "fbd/core/error.h"
#include "fbd/core/seeded_draw.h"

namespace fbd::train {

at::Tensor crop_windows(const at::Tensor& audio, const std::vector<int64_t>& starts,
                        int64_t length) {
  if (audio.dim() != 2 || static_cast<int64_t>(starts.size()) != audio.size(0))
    throw_internal_error("audio windows", "expects [B, L] audio and one start per row");
  const int64_t clip = audio.size(1);
  at::Tensor out = at::zeros({audio.size(0), length}, audio.options());
  for (int64_t i = 0; i < audio.size(0); ++i) {
    const int64_t s = starts[static_cast<size_t>(i)];
    const int64_t from = std::max<int64_t>(0, s), to = std::min<int64_t>(clip, s + length);
    if (to <= from) continue;
    out[i].narrow(0, from - s, to - from).copy_(audio[i].narrow(0, from, to - from));
  }
  return out;
}

std::vector<int64_t> draw_shifts(int64_t rows, const AudioAugmentation& a, uint64_t seed) {
  std::vector<int64_t> shifts(static_cast<size_t>(rows), 0);
  if (a.max_shift_samples <= 0) return shifts;
  SeededDraw draw(mix_seed(seed, 1));
  const int m = static_cast<int>(a.max_shift_samples);
  for (auto& s : shifts) s = draw.in_range(-m, m);
  return shifts;
}

at::Tensor apply_gain_and_noise(const at::Tensor& audio, const AudioAugmentation& a,
                                uint64_t seed) {
  if (a.max_gain_db <= 0 && a.noise_snr_db <= 0) return audio;
  SeededDraw draw(mix_seed(seed, 2));
  const int64_t rows = audio.size(0);
  std::vector<float> gain(static_cast<size_t>(rows), 1.0f), noise(static_cast<size_t>(rows), 0.0f);
  const at::Tensor power = audio.pow(2).mean(1);
  for (int64_t i = 0; i < rows; ++i) {
    if (a.max_gain_db > 0)
      gain[static_cast<size_t>(i)] =
          static_cast<float>(std::pow(10.0, (2 * draw.unit() - 1) * a.max_gain_db / 20));
    if (a.noise_snr_db > 0 && draw.chance(0.5))
      noise[static_cast<size_t>(i)] = static_cast<float>(
          std::sqrt(power[i].item<float>() * std::pow(10.0, -a.noise_snr_db / 10)));
  }
  at::Tensor out = audio * at::tensor(gain).view({rows, 1}).to(audio.device());
  if (a.noise_snr_db > 0) {
    auto generator = at::make_generator<at::CPUGeneratorImpl>(mix_seed(seed, 3));
    const at::Tensor white = at::randn(audio.sizes(), generator, audio.options());
    out = out + white * at::tensor(noise).view({rows, 1}) * at::tensor(gain).view({rows, 1});
  }
  return out;
}

}  // namespace fbd::train
