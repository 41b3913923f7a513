#include "fbd/dataset/splits.h"

#include "fbd/core/error.h"
#include "fbd/core/seeded_draw.h"

namespace fbd::dataset {

std::vector<Split> assign_splits(const std::vector<io::ManifestEntry>& entries, double train_share,
                                 uint64_t seed) {
  std::vector<Split> out;
  out.reserve(entries.size());
  for (const auto& e : entries) {
    if (!e.split.empty()) {
      try {
        out.push_back(parse_split(e.split));
      } catch (const Error& x) {
        throw_input_error(e.clip_id, std::string("manifest split: ") + x.what(), "split");
      }
      continue;
    }
    // A scene's recordings draw together, so a test scene is never learnt.
    const std::string key = e.scene.empty() ? e.clip_id : "scene:" + e.scene;
    const double u =
        static_cast<double>(hash_text(key, seed) >> 11) / static_cast<double>(1ull << 53);
    out.push_back(u < train_share ? Split::kTrain : Split::kTest);
  }
  return out;
}

}  // namespace fbd::dataset
