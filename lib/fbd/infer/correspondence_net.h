#pragma once
// The audio-visual correspondence network (MAVNet) at inference: a model file
// written by `fbd-train mavnet` that scores frame–audio pairs and draws the
// object's mask in each frame. Its input is made by the same functions that
// made the training pairs (clip::make_pair_input, train::rgbf_tensor).
#include <filesystem>
#include <memory>
#include <opencv2/core.hpp>
#include <vector>

#include "fbd/clip/pair_input.h"

namespace fbd::infer {

struct PairScore {
  float pair_probability = 0;  // that the frame belongs to the audio's impact sound
  cv::Mat mask;                // CV_8UC1 at the crop's size, 255 on the object
};

class CorrespondenceNet {
 public:
  // Throws fbd::Error (input) naming the file when it is not a MAVNet model.
  explicit CorrespondenceNet(const std::filesystem::path& model_file);
  ~CorrespondenceNet();
  CorrespondenceNet(const CorrespondenceNet&) = delete;
  CorrespondenceNet& operator=(const CorrespondenceNet&) = delete;

  // One score per pair: pairs[i] (a crop and its flow) with audio[i] (the
  // clip at the rate the network was trained on).
  std::vector<PairScore> score(const std::vector<clip::PairInput>& pairs,
                               const std::vector<std::vector<float>>& audio) const;
  const std::filesystem::path& path() const { return path_; }

 private:
  struct Impl;
  std::filesystem::path path_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace fbd::infer
