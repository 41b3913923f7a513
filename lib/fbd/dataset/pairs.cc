#include "fbd/dataset/pairs.h"

#include <algorithm>
#include <cmath>

#include "fbd/core/seeded_draw.h"

namespace fbd::dataset {

std::vector<int> sample_pair_frames(int frame_count, int collision_frame, int half_span, int n,
                                    uint64_t seed) {
  std::vector<int> out;
  if (frame_count <= 1 || n <= 0) return out;
  // Frame 0 has no previous frame for the flow.
  const int lo = std::max(1, collision_frame - half_span);
  const int hi = std::min(frame_count - 1, collision_frame + half_span);
  std::vector<int> pool;
  for (int f = lo; f <= hi; ++f) pool.push_back(f);
  if (pool.empty()) pool.push_back(std::min(1, frame_count - 1));
  SeededDraw(seed).shuffle(pool);
  for (int i = 0; i < n; ++i) out.push_back(pool[static_cast<size_t>(i) % pool.size()]);
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace fbd::dataset
