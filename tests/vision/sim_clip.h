#pragma once
// Loads a simulated clip (video, truth and masks) as ObjectFrames, optionally
// keeping every `step`-th frame to stand in for a lower frame rate. Shared by
// the tests and the accuracy benchmark.
#include <filesystem>
#include <string>
#include <vector>

#include "fbd/io/h5_store.h"
#include "fbd/io/manifest.h"
#include "fbd/io/media_reader.h"
#include "fbd/sim/truth.h"
#include "fbd/vision/object_track.h"

namespace fbd::vision::testing {

struct SimClip {
  sim::ClipTruth truth;
  std::vector<ObjectFrame> frames;
};

inline SimClip load_sim_clip(const std::filesystem::path& dataset, const io::ManifestEntry& entry,
                             int step = 1) {
  SimClip clip;
  const auto truth_dir = dataset / "truth";
  clip.truth = sim::read_truth(truth_dir / (entry.clip_id + ".json"));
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
