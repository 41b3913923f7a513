// The one seeded generator: SplitMix64's published values, and draws that
// depend on nothing but the seed.
#include <gtest/gtest.h>

#include <algorithm>
#include <numeric>

#include "fbd/core/seeded_draw.h"

namespace fbd {
namespace {

TEST(SeededDraw, IsSplitMix64) {
  // The reference generator seeded with 0 starts with these.
  SeededDraw d(0);
  EXPECT_EQ(d.next(), 0xE220A8397B1DCDAFull);
  EXPECT_EQ(d.next(), 0x6E789E6AA1B965F4ull);
  EXPECT_EQ(splitmix64(0), 0xE220A8397B1DCDAFull);
}

TEST(SeededDraw, DrawsStayInRangeAndShufflesArePermutations) {
  SeededDraw d(42);
  for (int i = 0; i < 1000; ++i) {
    EXPECT_LT(d.index(7), 7u);
    const double u = d.unit();
    EXPECT_TRUE(u >= 0 && u < 1);
    const int k = d.in_range(-3, 3);
    EXPECT_TRUE(k >= -3 && k <= 3);
  }
  std::vector<int> v(50), w;
  std::iota(v.begin(), v.end(), 0);
  w = v;
  SeededDraw(9).shuffle(v);
  SeededDraw(9).shuffle(w);
  EXPECT_EQ(v, w) << "same seed, same order";
  EXPECT_TRUE(std::is_permutation(v.begin(), v.end(), w.begin()));
  std::vector<int> sorted = v;
  std::sort(sorted.begin(), sorted.end());
  EXPECT_NE(v, sorted);
}

TEST(SeededHash, NamesAndSeedsGiveStableDistinctValues) {
  EXPECT_EQ(hash_text("clip00001", 1), hash_text("clip00001", 1));
  EXPECT_NE(hash_text("clip00001", 1), hash_text("clip00002", 1));
  EXPECT_NE(hash_text("clip00001", 1), hash_text("clip00001", 2));
  EXPECT_NE(mix_seed(1, 2), mix_seed(2, 1));
}

}  // namespace
}  // namespace fbd
