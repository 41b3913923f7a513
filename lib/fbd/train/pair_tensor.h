#pragma once
// MAVNet's RGB-F input from what the store holds and from what the clip chain
// makes (clip::make_pair_input), through one conversion, so training and
// inference cannot see different inputs.
#include <ATen/core/Tensor.h>

#include "fbd/clip/pair_input.h"

namespace fbd::train {

// Flow in crop pixels is divided by this: motions inside a crop are a few
// pixels per frame, so the channels stay near the RGB's [0, 1].
inline constexpr double kFlowUnitPx = 4.0;

// rgb uint8 [B, H, W, 3] and flow float [B, H, W, 2] (pixels) → float
// [B, 5, H, W]: R, G, B in [0, 1], then dx, dy in units of kFlowUnitPx.
at::Tensor rgbf_batch(const at::Tensor& rgb, const at::Tensor& flow_px);

// One pair from the clip chain → [1, 5, H, W].
at::Tensor rgbf_tensor(const clip::PairInput& pair);

// [B, 5, H, W] → [B, 5, size, size]: bilinear, with the flow's pixels
// rescaled to the new size (a smaller network input on slow machines).
// Returns the input unchanged when it already has that size.
at::Tensor resize_rgbf(const at::Tensor& rgbf, int64_t size);
// Masks [B, 1, H, W] in {0, 1} → [B, 1, size, size], a pixel set where most
// of its area was.
at::Tensor resize_mask(const at::Tensor& mask, int64_t size);

// The store's int16 flow → pixels (dataset/store_schema.h's scale).
at::Tensor dequantise_flow(const at::Tensor& stored);

}  // namespace fbd::train
