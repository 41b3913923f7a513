#include "fbd/train/pair_tensor.h"

#include <ATen/ATen.h>

#include "fbd/core/error.h"
#include "fbd/dataset/store_schema.h"

namespace fbd::train {

at::Tensor rgbf_batch(const at::Tensor& rgb, const at::Tensor& flow_px) {
  if (rgb.dim() != 4 || rgb.size(3) != 3 || flow_px.dim() != 4 || flow_px.size(3) != 2 ||
      rgb.size(0) != flow_px.size(0) || rgb.size(1) != flow_px.size(1) ||
      rgb.size(2) != flow_px.size(2))
    throw_internal_error("rgbf input",
                         "expects rgb [B, H, W, 3] and flow [B, H, W, 2] of one size");
  const at::Tensor colour = rgb.to(at::kFloat).div(255.0);
  const at::Tensor motion = flow_px.to(at::kFloat).div(kFlowUnitPx);
  return at::cat({colour, motion}, 3).permute({0, 3, 1, 2}).contiguous();
}

at::Tensor rgbf_tensor(const clip::PairInput& pair) {
  if (pair.rgb.type() != CV_8UC3 || pair.flow.type() != CV_32FC2 ||
      pair.rgb.size() != pair.flow.size())
    throw_internal_error("rgbf input",
                         "expects an RGB CV_8UC3 crop and a CV_32FC2 flow of its size");
  const cv::Mat rgb = pair.rgb.isContinuous() ? pair.rgb : pair.rgb.clone();
  const cv::Mat flow = pair.flow.isContinuous() ? pair.flow : pair.flow.clone();
  const at::Tensor r = at::from_blob(const_cast<uint8_t*>(rgb.ptr<uint8_t>()),
                                     {1, rgb.rows, rgb.cols, 3}, at::kByte);
  const at::Tensor f = at::from_blob(const_cast<float*>(flow.ptr<float>()),
                                     {1, flow.rows, flow.cols, 2}, at::kFloat);
  return rgbf_batch(r, f);  // copies: the result owns its memory
}

at::Tensor resize_rgbf(const at::Tensor& rgbf, int64_t size) {
  if (rgbf.size(2) == size && rgbf.size(3) == size) return rgbf;
  const std::vector<int64_t> shape{size, size};
  at::Tensor out = at::upsample_bilinear2d(rgbf, at::IntArrayRef(shape), /*align_corners=*/false);
  // Flow is in crop pixels: a smaller crop moves fewer of them.
  out.narrow(1, 3, 2).mul_(static_cast<double>(size) / static_cast<double>(rgbf.size(3)));
  return out;
}

at::Tensor resize_mask(const at::Tensor& mask, int64_t size) {
  if (mask.size(2) == size && mask.size(3) == size) return mask;
  return at::adaptive_avg_pool2d(mask, {size, size}).gt(0.5).to(mask.scalar_type());
}

at::Tensor dequantise_flow(const at::Tensor& stored) {
  return stored.to(at::kFloat).mul(dataset::schema::kFlowScalePx);
}

}  // namespace fbd::train
