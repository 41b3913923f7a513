#pragma once
// The depth regressor's samples of one stored sequence (docs/formats.md,
// /depth/<split>): per frame rate with a video collision time, the audio
// from --depth-lead-s before that time (clip::cut_depth_clip, which
// inference also uses) and the time's sample index in it.
#include <cstdint>
#include <string>
#include <vector>

#include "fbd/dataset/build_config.h"
#include "fbd/dataset/names.h"
#include "fbd/io/h5_store.h"

namespace fbd::dataset {

struct DepthSamples {
  uint64_t clip_samples = 0;  // length of each clip
  std::vector<float> audio;   // [n, clip_samples]
  std::vector<int32_t> video_sample, fps, sequence;
  std::vector<float> distance_m;
  std::vector<uint8_t> oracle_video_time;
  size_t size() const { return fps.size(); }
};

// The samples of sequence `group` of a part (or store) file, numbered
// `sequence_index` in the store's index.
DepthSamples depth_samples_of(const io::H5Store& part, const std::string& group,
                              int32_t sequence_index, VideoTimeSource source,
                              const BuildConfig& config);

// Appends them to /depth/<split> of `store`.
void append_depth_samples(io::H5Store& store, Split split, const DepthSamples& samples);

}  // namespace fbd::dataset
