#pragma once
// Deterministic random streams: every clip and every effect draws from its own
// stream derived from (seed, clip index, stream id), so results do not depend
// on thread scheduling or on which effects are switched on.
#include <cstdint>
#include <random>

#include "fbd/core/seeded_draw.h"

namespace fbd::sim {

using Rng = std::mt19937_64;

using ::fbd::splitmix64;

// Stream ids in use; add new ones at the end so old datasets stay reproducible.
enum class RngStream : uint64_t {
  kScenario = 1,
  kPhysics,
  kScene,
  kRender,
  kSound,
  kPropagation,
  kNoise,
  kLidar,
  kAvOffset,
  kCapture,  // rate, zoom, shutter, exposure, shake and clutter choices (a SeededDraw)
};

// The seed of one clip's stream.
inline uint64_t stream_seed(uint64_t seed, uint64_t clip_index, RngStream stream) {
  return splitmix64(splitmix64(seed) ^ splitmix64(clip_index * 1315423911ull) ^
                    static_cast<uint64_t>(stream));
}

// A draw in [lo, hi): libstdc++ computes lo + (hi - lo) * u for u in [0, 1).
inline double uniform(Rng& rng, double lo, double hi) {
  return std::uniform_real_distribution<double>(lo, hi)(rng);
}

inline Rng make_rng(uint64_t seed, uint64_t clip_index, RngStream stream) {
  return Rng(stream_seed(seed, clip_index, stream));
}

// Newer draws use SplitMix64 throughout (core/seeded_draw.h), so they come
// out the same with every standard library.
inline SeededDraw make_draw(uint64_t seed, uint64_t clip_index, RngStream stream) {
  return SeededDraw(stream_seed(seed, clip_index, stream));
}

}  // namespace fbd::sim
