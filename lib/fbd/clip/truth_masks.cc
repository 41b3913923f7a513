#include "fbd/clip/truth_masks.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>

#include "fbd/core/error.h"
#include "fbd/io/h5_store.h"
#include "fbd/vision/camera_motion.h"

namespace fbd::clip {

TruthMasks::TruthMasks(std::filesystem::path mask_file, std::vector<io::TruthEvent> events)
    : file_(std::move(mask_file)), events_(std::move(events)) {
  // Truth masks may come from other writers (h5py's default format).
  io::H5Store store = io::H5Store::open_read(file_, io::H5Checks::kAnyFormat);
  t_s_ = store.read<double>("/t_s");
  const io::Dims d = store.dims("/mask");
  if (d.size() != 3 || d[0] != t_s_.size())
    throw_input_error(file_.string(), "/mask is not frames × height × width over /t_s");
  height_ = static_cast<int>(d[1]);
  width_ = static_cast<int>(d[2]);
}

int TruthMasks::body_heard_at(double t_onset_s) const {
  constexpr double kWithinS = 0.03;
  const io::TruthEvent* best = nullptr;
  for (const io::TruthEvent& e : events_)
    if (e.audible && std::abs(e.t_audio_arrival_s - t_onset_s) <= kWithinS &&
        (!best ||
         std::abs(e.t_audio_arrival_s - t_onset_s) < std::abs(best->t_audio_arrival_s - t_onset_s)))
      best = &e;
  return best ? best->body : 0;
}

vision::MovingRegion TruthMasks::masks(const FrameWindow& window, const ContactPrior& prior) const {
  vision::MovingRegion out;
  out.masks.resize(window.size());
  out.boxes.resize(window.size());
  // The truth frame at each window frame's time (−1: none).
  std::vector<int64_t> match(window.size(), -1);
  int64_t lo = std::numeric_limits<int64_t>::max(), hi = -1;
  for (size_t i = 0; i < window.size(); ++i) {
    const auto it = std::lower_bound(t_s_.begin(), t_s_.end(), window.t_s[i] - 1e-4);
    if (it == t_s_.end() || std::abs(*it - window.t_s[i]) > 1e-4) continue;
    match[i] = it - t_s_.begin();
    lo = std::min(lo, match[i]);
    hi = std::max(hi, match[i]);
  }
  if (hi < 0) return out;
  const int label = body_heard_at(prior.t_onset_s) + 1;
  // Only the window's frames: a clip's whole stack is tens of MB.
  io::H5Store store = io::H5Store::open_read(file_, io::H5Checks::kAnyFormat);
  const std::vector<uint8_t> rows = store.read_rows<uint8_t>("/mask", static_cast<uint64_t>(lo),
                                                             static_cast<uint64_t>(hi - lo + 1));
  const size_t plane = static_cast<size_t>(width_) * height_;
  for (size_t i = 0; i < window.size(); ++i) {
    if (match[i] < 0) continue;
    const cv::Mat labels(
        height_, width_, CV_8UC1,
        const_cast<uint8_t*>(rows.data() + static_cast<size_t>(match[i] - lo) * plane));
    cv::Mat mask = labels == label;
    // Drawn at another size than the video: brought to the frame's.
    const cv::Size frame = window.bgr[i].size();
    if (mask.size() != frame) {
      cv::resize(mask, mask, frame, 0, 0, cv::INTER_NEAREST);
    }
    const cv::Rect box = cv::boundingRect(mask);
    if (box.area() == 0) continue;
    out.masks[i] = mask;
    out.boxes[i] = box;
    out.union_box = out.found_frames == 0 ? box : (out.union_box | box);
    ++out.found_frames;
  }
  // The truth draws the object, not the camera: the timing still needs the
  // camera's motion taken out of the positions (a hand-held clip).
  if (out.found_frames > 0)
    out.camera_to_key =
        vision::camera_motion_to_key(window.bgr, window.nearest_frame(prior.t_key_s()));
  return out;
}

}  // namespace fbd::clip
