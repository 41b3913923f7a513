#include "fbd/infer/mavnet_masks.h"

#include <chrono>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <optional>

#include "fbd/audio/impact_clip.h"
#include "fbd/clip/pair_input.h"
#include "fbd/core/error.h"
#include "fbd/vision/camera_motion.h"
#include "fbd/vision/object_box.h"
#include "fbd/vision/untouched_zeros.h"

namespace fbd::infer {

MavnetMasks::MavnetMasks(std::shared_ptr<const CorrespondenceNet> net, const io::AudioTrack& track,
                         MavnetMaskOptions options,
                         std::shared_ptr<SegmentationCache> segmentations)
    : net_(std::move(net)),
      track_(track),
      options_(options),
      flow_(vision::make_optical_flow(options.flow)),
      segmentations_(segmentations ? std::move(segmentations)
                                   : std::make_shared<SegmentationCache>(options.proposal)) {
  if (!net_) throw_internal_error("MavnetMasks", "needs a network");
  if (options_.crop_size < 8) throw_input_error("crop size", "must be at least 8 pixels");
}

namespace {
int64_t micros(double t_s) {
  return static_cast<int64_t>(std::llround(t_s * 1e6));
}
}  // namespace

vision::MovingRegion MavnetMasks::masks(const clip::FrameWindow& window,
                                        const clip::ContactPrior& prior) const {
  const auto start = std::chrono::steady_clock::now();
  std::lock_guard<std::mutex> busy(cache_mutex_);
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
  const cv::Size frame_size = window.bgr[0].size();

  // The crop: proposed by the first window of this impact, kept by the rest.
  const size_t key_frame = window.nearest_frame(prior.t_key_s());
  const int64_t impact_key = micros(prior.t_onset_s);
  std::optional<std::vector<cv::Matx23d>> camera;  // the proposal's, where it ran
  auto found = cache_.find(impact_key);
  if (found == cache_.end()) {
    ImpactCache fresh;
    const vision::MovingRegion proposal = segmentations_->segment(window, key_frame);
    if (proposal.found_frames > 0)
      fresh.box = vision::square_crop(proposal.union_box, frame_size, options_.crop_size);
    camera = proposal.camera_to_key;
    found = cache_.emplace(impact_key, std::move(fresh)).first;
  }
  ImpactCache& cache = found->second;
  c.box = cache.box;
  if (cache.box.empty()) return finish("no moving region to crop");

  // Score the frames this impact has not seen yet.
  const std::vector<cv::Mat> crops = clip::crop_frames(window.bgr, cache.box, options_.crop_size);
  std::vector<size_t> todo;
  for (size_t k = 0; k < window.size(); ++k)
    if (!cache.frames.count(micros(window.t_s[k]))) todo.push_back(k);
  if (!todo.empty()) {
    std::vector<clip::PairInput> pairs;
    std::vector<std::vector<float>> own_audio;
    for (size_t k : todo) {
      pairs.push_back(clip::make_pair_input(crops, k, *flow_));
      // Correspondence: the frame with the audio of its own time.
      own_audio.push_back(audio::extract_clip(track_, window.t_s[k] - options_.impact_lead_s,
                                              options_.impact_clip_s)
                              .samples);
    }
    const std::vector<PairScore> paired = net_->score(pairs, own_audio);
    // Masks: every frame with the impact clip of this window's sound.
    const std::vector<float> impact =
        audio::extract_clip(track_, prior.t_onset_s - options_.impact_lead_s,
                            options_.impact_clip_s)
            .samples;
    const std::vector<PairScore> drawn =
        net_->score(pairs, std::vector<std::vector<float>>(pairs.size(), impact));
    for (size_t i = 0; i < todo.size(); ++i)
      cache.frames[micros(window.t_s[todo[i]])] = {paired[i].pair_probability, drawn[i].mask};
  }

  std::vector<const FrameScore*> scores;
  for (size_t k = 0; k < window.size(); ++k) {
    scores.push_back(&cache.frames.at(micros(window.t_s[k])));
    c.pair_probability.push_back(scores.back()->pair_probability);
    if (scores.back()->pair_probability > options_.pair_threshold) ++c.paired_frames;
  }
  if (c.paired_frames == 0) return finish("no frame paired with the impact sound");
  for (size_t k = 0; k < window.size(); ++k) {
    const cv::Mat& mask = scores[k]->mask;
    if (cv::countNonZero(mask) == 0) continue;
    cv::Mat in_box;
    cv::resize(mask, in_box, cache.box.size(), 0, 0, cv::INTER_NEAREST);
    cv::Mat full = vision::untouched_zeros(frame_size, CV_8UC1);
    in_box.copyTo(full(cache.box));
    // Only the proposal's box holds pixels: the rest of `full` stays unread.
    const cv::Rect in = cv::boundingRect(in_box);
    const cv::Rect b = in.empty() ? cv::Rect() : in + cache.box.tl();
    out.masks[k] = full;
    out.boxes[k] = b;
    out.union_box = out.found_frames == 0 ? b : (out.union_box | b);
    ++out.found_frames;
  }
  c.mask_frames = out.found_frames;
  // The network's masks do not carry the camera's motion: the proposal's
  // stabilisation, or the same fit on its own for the impact's later windows.
  if (out.found_frames > 0)
    out.camera_to_key = camera ? *camera : vision::camera_motion_to_key(window.bgr, key_frame);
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
