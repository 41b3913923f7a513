#pragma once
// Deterministic random streams: every clip and every effect draws from its own
// stream derived from (seed, clip index, stream id), so results do not depend
// on thread scheduling or on which effects are switched on.
#include <cstdint>
#include <random>

namespace fbd::sim {

using Rng = std::mt19937_64;

inline uint64_t splitmix64(uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

// Stream ids in use; add new ones at the end so old datasets stay reproducible.
enum class RngStream : uint64_t {
  kScenario = 1, kPhysics, kScene, kRender, kSound, kPropagation, kNoise, kLidar, kAvOffset
};

inline Rng make_rng(uint64_t seed, uint64_t clip_index, RngStream stream) {
  return Rng(splitmix64(splitmix64(seed) ^ splitmix64(clip_index * 1315423911ull) ^
                        static_cast<uint64_t>(stream)));
}

}  // namespace fbd::sim
