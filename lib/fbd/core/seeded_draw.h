#pragma once
// Seeded hashing and draws for everything that must come out the same on
// every machine and standard library (splits, pair frames, quiet clips,
// multi-collision placements): SplitMix64 throughout, never a
// std::*_distribution or std::shuffle, whose results the standard leaves to
// each library.
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace fbd {

inline constexpr uint64_t kGoldenGamma = 0x9E3779B97F4A7C15ull;

// SplitMix64's output for state `x`: a well-mixed 64-bit value.
inline uint64_t splitmix64(uint64_t x) {
  x += kGoldenGamma;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

// A seed for one purpose derived from a parent seed and a value (order matters).
inline uint64_t mix_seed(uint64_t seed, uint64_t value) {
  return splitmix64(seed ^ splitmix64(value));
}

// A stable 64-bit id of a name (clip ids, sequence ids, split names):
// FNV-1a seeded by `seed`, then a final avalanche.
inline uint64_t hash_text(const std::string& text, uint64_t seed = 0) {
  uint64_t h = 1469598103934665603ull ^ (seed * kGoldenGamma);
  for (unsigned char c : text) h = (h ^ c) * 1099511628211ull;
  h ^= h >> 33;
  h *= 0xff51afd7ed558ccdull;
  h ^= h >> 33;
  return h;
}

// A SplitMix64 stream.
class SeededDraw {
 public:
  explicit SeededDraw(uint64_t seed) : state_(seed) {}
  uint64_t next() {
    const uint64_t out = splitmix64(state_);
    state_ += kGoldenGamma;
    return out;
  }
  // In [0, n) for n > 0 (the modulo's bias is below 2⁻⁴⁰ for the sizes used here).
  size_t index(size_t n) { return static_cast<size_t>(next() % n); }
  double unit() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }  // [0, 1)
  bool chance(double p) { return unit() < p; }
  int in_range(int lo, int hi) {  // [lo, hi]
    return lo + static_cast<int>(index(static_cast<size_t>(hi - lo + 1)));
  }
  template <typename T>
  void shuffle(std::vector<T>& v) {  // Fisher–Yates
    for (size_t i = v.size(); i > 1; --i) std::swap(v[i - 1], v[index(i)]);
  }

 private:
  uint64_t state_;
};

}  // namespace fbd
