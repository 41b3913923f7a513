#include "fbd/dataset/splits.h"

namespace fbd::dataset {
namespace {
uint64_t fnv1a(const std::string& s, uint64_t seed) {
  uint64_t h = 1469598103934665603ull ^ (seed * 0x9E3779B97F4A7C15ull);
  for (unsigned char c : s) {
    h ^= c;
    h *= 1099511628211ull;
  }
  h ^= h >> 33;
  h *= 0xff51afd7ed558ccdull;
  h ^= h >> 33;
  return h;
}
}  // namespace

std::vector<std::string> assign_splits(const std::vector<io::ManifestEntry>& entries,
                                       double train_share, uint64_t seed) {
  std::vector<std::string> out;
  out.reserve(entries.size());
  for (const auto& e : entries) {
    if (!e.split.empty()) {
      out.push_back(e.split);
      continue;
    }
    const double u =
        static_cast<double>(fnv1a(e.clip_id, seed) >> 11) / static_cast<double>(1ull << 53);
    out.push_back(u < train_share ? "train" : "test");
  }
  return out;
}

}  // namespace fbd::dataset
