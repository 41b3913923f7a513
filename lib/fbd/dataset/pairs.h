#pragma once
// Audio-visual pairs for the correspondence network, as the study built them:
// per sequence, `n` valid pairs (frames around the collision with the impact
// clip A_impact) and `n` invalid ones — half with audio of the same recording
// that holds no impact, half with another sequence's A_impact (a different
// object), whose audio is attached when the store is assembled. Quiet audio
// clips come from fbd::audio::sample_quiet_clips.
#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

namespace fbd::dataset {

enum class PairKind : int32_t {
  kValid = 0,        // frame of the sequence + its own A_impact
  kQuietAudio = 1,   // frame + audio of the same recording without an impact
  kOtherImpact = 2,  // frame + A_impact of another sequence showing another object
};

struct Pair {
  PairKind kind = PairKind::kValid;
  int frame = 0;             // index into the sequence's frames (its crop is the pair's image)
  cv::Mat flow;              // CV_32FC2 flow from this frame to the previous one, crop pixels
  cv::Mat mask;              // CV_8UC1 0/1; zeros for invalid pairs
  std::vector<float> audio;  // empty for kOtherImpact until assembly
  uint8_t label = 0;         // 1 for valid pairs
};

// Frames for the valid pairs: `n` indices spread over the frames within
// `half_span` frames of the collision frame (repeats when there are fewer).
std::vector<int> sample_pair_frames(int frame_count, int collision_frame, int half_span, int n,
                                    uint64_t seed);

}  // namespace fbd::dataset
