#pragma once
// A causal Butterworth low-pass filter (cascaded biquads), the partner of
// highpass.h: causal so that energy arriving at t is never moved before t.
#include <vector>

namespace fbd::audio {

// Filters `samples` with an order-`order` Butterworth low-pass at
// `cutoff_hz` (order even, 2..8). The track's first sample is taken as the
// level before it, so the filter starts settled. Throws fbd::Error (input)
// on a bad rate, cutoff or order.
std::vector<float> lowpass_butterworth(const std::vector<float>& samples, int sample_rate_hz,
                                       double cutoff_hz, int order = 4);

}  // namespace fbd::audio
