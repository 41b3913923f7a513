#include "fbd/dataset/splits.h"

#include "fbd/core/seeded_draw.h"

namespace fbd::dataset {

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
        static_cast<double>(hash_text(e.clip_id, seed) >> 11) / static_cast<double>(1ull << 53);
    out.push_back(u < train_share ? "train" : "test");
  }
  return out;
}

}  // namespace fbd::dataset
