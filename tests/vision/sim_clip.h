#pragma once
// Loads a simulated clip (video, truth and masks) as ObjectFrames, optionally
// keeping every `step`-th frame to stand in for a lower frame rate. Shared by
// the tests and the accuracy benchmark. The truth masks label each body
// (index + 1), so a multi-body clip can be timed one body at a time.
#include <filesystem>
#include <string>
#include <vector>

#include "fbd/io/h5_store.h"
#include "fbd/io/manifest.h"
#include "fbd/io/media_reader.h"
#include "fbd/io/truth.h"
#include "fbd/vision/object_track.h"

namespace fbd::vision::testing {

struct SimClip {
  io::ClipTruth truth;
  std::vector<ObjectFrame> frames;  // mask: every body (empty without truth masks)
  std::vector<cv::Mat> labels;      // per frame: body index + 1, 0 elsewhere
};

// The clip's frames with the mask of one body only (the truth event's `body`).
inline std::vector<ObjectFrame> body_frames(const SimClip& clip, int body) {
  std::vector<ObjectFrame> out = clip.frames;
  for (size_t k = 0; k < out.size() && k < clip.labels.size(); ++k)
    out[k].mask = clip.labels[k] == body + 1;
  return out;
}

inline SimClip load_sim_clip(const std::filesystem::path& dataset, const io::ManifestEntry& entry,
                             int step = 1) {
  SimClip clip;
  const auto truth_dir = dataset / "truth";
  clip.truth = io::read_truth(truth_dir / (entry.clip_id + ".json"));
  io::MediaReader reader(dataset / entry.video);
  std::vector<io::VideoFrame> video = reader.read_video();
  std::vector<uint8_t> masks;
  io::Dims dims;
  if (!clip.truth.mask_file.empty()) {
    const io::H5Store store = io::H5Store::open_read(truth_dir / clip.truth.mask_file);
    masks = store.read<uint8_t>("/mask", &dims);
  }
  for (size_t k = 0; k < video.size(); k += step) {
    ObjectFrame f;
    f.bgr = video[k].bgr;
    f.t_s = video[k].t_s;
    if (!masks.empty() && k < dims[0]) {
      cv::Mat m(static_cast<int>(dims[1]), static_cast<int>(dims[2]), CV_8UC1,
                masks.data() + k * dims[1] * dims[2]);
      clip.labels.push_back(m.clone());
      f.mask = m > 0;
    } else if (k < clip.truth.frames.size()) {
      const auto& b = clip.truth.frames[k].bbox;
      f.bbox = cv::Rect(b[0], b[1], b[2], b[3]);
    }
    clip.frames.push_back(std::move(f));
  }
  return clip;
}

}  // namespace fbd::vision::testing
