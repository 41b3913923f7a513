#include "fbd/infer/mavnet_masks.h"

#include <chrono>
#include <opencv2/imgproc.hpp>

#include "fbd/audio/impact_clip.h"
#include "fbd/clip/pair_input.h"
#include "fbd/core/error.h"
#include "fbd/vision/object_box.h"

namespace fbd::infer {

MavnetMasks::MavnetMasks(std::shared_ptr<const CorrespondenceNet> net,
                         const io::AudioTrack& track, MavnetMaskOptions options)
    : net_(std::move(net)),
      track_(track),
      options_(options),
      flow_(vision::make_optical_flow(options.flow)) {
  if (!net_) throw_internal_error("MavnetMasks", "needs a network");
  if (options_.crop_size < 8) throw_input_error("crop size", "must be at least 8 pixels");
}

vision::MovingRegion MavnetMasks::masks(const clip::FrameWindow& window,
                                        const clip::ContactPrior& prior) const {
  const auto start = std::chrono::steady_clock::now();
  WindowCorrespondence c;
  c.t_onset_s = prior.t_onset_s;
  c.t_s = window.t_s;
  vision::MovingRegion out;
  auto finish = [&](std::string reason) {
    c.reason = std::move(reason);
    c.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::lock_guard<std::mutex> lock(mutex_);
    log_.push_back(std::move(c));
    return out;
  };
  if (window.empty()) return finish("empty window");
  out.masks.assign(window.size(), cv::Mat());
  out.boxes.assign(window.size(), cv::Rect());

  const vision::MovingRegion proposal = vision::segment_moving_region(
      window.bgr, window.nearest_frame(prior.t_key_s()), options_.proposal);
  if (proposal.found_frames == 0) return finish("no moving region to crop");
  const cv::Size frame_size = window.bgr[0].size();
  c.box = vision::square_crop(proposal.union_box, frame_size, options_.crop_size);
  const std::vector<cv::Mat> crops = clip::crop_frames(window.bgr, c.box, options_.crop_size);
  std::vector<clip::PairInput> pairs;
  pairs.reserve(crops.size());
  for (size_t k = 0; k < crops.size(); ++k)
    pairs.push_back(clip::make_pair_input(crops, k, *flow_));

  // Correspondence: each frame with the audio of its own time.
  std::vector<std::vector<float>> own_audio;
  own_audio.reserve(pairs.size());
  for (double t : window.t_s)
    own_audio.push_back(
        audio::extract_clip(track_, t - options_.impact_lead_s, options_.impact_clip_s).samples);
  for (const PairScore& s : net_->score(pairs, own_audio)) {
    c.pair_probability.push_back(s.pair_probability);
    if (s.pair_probability > options_.pair_threshold) ++c.paired_frames;
  }
  if (c.paired_frames == 0) return finish("no frame paired with the impact sound");

  // Masks: every frame with the impact clip of this window's sound.
  const std::vector<float> impact =
      audio::extract_clip(track_, prior.t_onset_s - options_.impact_lead_s, options_.impact_clip_s)
          .samples;
  const std::vector<PairScore> scored =
      net_->score(pairs, std::vector<std::vector<float>>(pairs.size(), impact));
  for (size_t k = 0; k < scored.size(); ++k) {
    if (cv::countNonZero(scored[k].mask) == 0) continue;
    cv::Mat in_box;
    cv::resize(scored[k].mask, in_box, c.box.size(), 0, 0, cv::INTER_NEAREST);
    cv::Mat full = cv::Mat::zeros(frame_size, CV_8UC1);
    in_box.copyTo(full(c.box));
    const cv::Rect b = cv::boundingRect(full);
    out.masks[k] = full;
    out.boxes[k] = b;
    out.union_box = out.found_frames == 0 ? b : (out.union_box | b);
    ++out.found_frames;
  }
  c.mask_frames = out.found_frames;
  return finish(out.found_frames == 0 ? "the network drew no mask" : "");
}

std::vector<WindowCorrespondence> MavnetMasks::log() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return log_;
}

void MavnetMasks::clear_log() {
  std::lock_guard<std::mutex> lock(mutex_);
  log_.clear();
}

}  // namespace fbd::infer
