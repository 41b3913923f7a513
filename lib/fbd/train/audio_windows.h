#pragma once
// Audio rows cut and augmented the same way for every task: windows at
// per-row starts (zeros outside the clip), and seeded gain and noise.
#include <ATen/core/Tensor.h>

#include <cstdint>
#include <vector>

namespace fbd::train {

// audio [B, L] → [B, length]: row i from starts[i] (may be negative or run
// past the end; those samples are 0).
at::Tensor crop_windows(const at::Tensor& audio, const std::vector<int64_t>& starts,
                        int64_t length);

struct AudioAugmentation {
  int64_t max_shift_samples = 0;  // uniform in ±this
  double max_gain_db = 0;         // uniform in ±this
  double noise_snr_db = 0;  // > 0: white noise this far below the row's power, on half the rows
};

// Per-row shifts drawn from `seed` (all 0 without a shift).
std::vector<int64_t> draw_shifts(int64_t rows, const AudioAugmentation& a, uint64_t seed);
// Gain and noise on [B, L], drawn from `seed`.
at::Tensor apply_gain_and_noise(const at::Tensor& audio, const AudioAugmentation& a, uint64_t seed);

}  // namespace fbd::train
