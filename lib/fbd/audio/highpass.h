#pragma once
// A causal Butterworth high-pass filter (cascaded biquads). Causal on purpose:
// a zero-phase filter would smear energy from a transient to before it and so
// move an onset earlier; a causal one passes a step at once.
#include <vector>

namespace fbd::audio {

// Filters `samples` with an order-`order` Butterworth high-pass at `cutoff_hz`
// (order even, 2..8). The track is extended before its start by an odd
// reflection, so neither a DC offset nor the abrupt start makes a transient.
// Throws fbd::Error (input) on a bad rate, cutoff or order.
std::vector<float> highpass_butterworth(const std::vector<float>& samples, int sample_rate_hz,
                                        double cutoff_hz, int order = 4);

}  // namespace fbd::audio
