#include "fbd/clip/pair_input.h"

#include <opencv2/imgproc.hpp>

#include "fbd/core/error.h"

namespace fbd::clip {

std::vector<cv::Mat> crop_frames(const std::vector<cv::Mat>& frames_bgr, const cv::Rect& box,
                                 int size) {
  std::vector<cv::Mat> crops;
  crops.reserve(frames_bgr.size());
  for (const cv::Mat& f : frames_bgr) {
    cv::Mat crop;
    cv::resize(f(box), crop, {size, size}, 0, 0, cv::INTER_AREA);
    crops.push_back(crop);
  }
  return crops;
}

PairInput make_pair_input(const std::vector<cv::Mat>& crops_bgr, size_t frame,
                          vision::OpticalFlow& flow) {
  if (frame >= crops_bgr.size())
    throw_input_error("pair input", "frame " + std::to_string(frame) + " is outside the " +
                                        std::to_string(crops_bgr.size()) + " crops");
  PairInput in;
  cv::cvtColor(crops_bgr[frame], in.rgb, cv::COLOR_BGR2RGB);
  in.flow = flow.compute(crops_bgr[frame], crops_bgr[frame > 0 ? frame - 1 : 0]);
  return in;
}

}  // namespace fbd::clip
