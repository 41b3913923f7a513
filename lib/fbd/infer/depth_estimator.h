#pragma once
// The depth regressor at inference: a model file written by `fbd-train
// depth`, fed the recording's audio around the video contact time through
// the same cut (clip::cut_depth_clip) and input (train::make_depth_input)
// that made its training samples.
#include <filesystem>
#include <memory>
#include <string>

#include "fbd/io/media.h"

namespace fbd::infer {

class DepthEstimator {
 public:
  // Throws fbd::Error (input) naming the file when it is not a depth model,
  // or a variant inference does not run (object features need the crop).
  explicit DepthEstimator(const std::filesystem::path& model_file);
  ~DepthEstimator();
  DepthEstimator(const DepthEstimator&) = delete;
  DepthEstimator& operator=(const DepthEstimator&) = delete;

  // The depth of the collision whose contact the video puts at t_video_s.
  // Throws fbd::Error (input) when the track's rate is not the model's.
  double depth_m(const io::AudioTrack& track, double t_video_s) const;
  // direct (the highlight, metres out), no-highlight or indirect (onset labels).
  std::string variant() const;
  int audio_rate_hz() const;
  const std::filesystem::path& path() const { return path_; }

 private:
  struct Impl;
  std::filesystem::path path_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace fbd::infer
