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
  kAvOffset
};

inline Rng make_rng(uint64_t seed, uint64_t clip_index, RngStream stream) {
  return Rng(splitmix64(splitmix64(seed) ^ splitmix64(clip_index * 1315423911ull) ^
                        static_cast<uint64_t>(stream)));
}

}  // namespace fbd::sim
