// Frame-rate variants thinned from the real timestamps.
#include <gtest/gtest.h>

#include <cmath>

#include "fbd/vision/decimation.h"

namespace fbd::vision {
namespace {

TEST(Decimation, ThinsConstantAndVariableRates) {
  std::vector<double> t;
  for (int i = 0; i < 48; ++i) t.push_back(i / 240.0);
  const auto k120 = decimate_frames(t, 120);
  ASSERT_EQ(k120.size(), 24u);
  for (size_t i = 0; i < k120.size(); ++i) EXPECT_EQ(k120[i], 2 * i);
  const auto k30 = decimate_frames(t, 30);
  ASSERT_EQ(k30.size(), 6u);
  EXPECT_EQ(k30[1], 8u);
  EXPECT_EQ(decimate_frames(t, 480).size(), t.size());
  // A dropped source frame: the next kept frame is the nearest later one, and the grid does not
  // slip.
  std::vector<double> vfr = t;
  vfr.erase(vfr.begin() + 8);
  const auto k = decimate_frames(vfr, 30);
  for (size_t i = 1; i < k.size(); ++i)
    EXPECT_NEAR(vfr[k[i]] - vfr[k[0]], i / 30.0, 1.0 / 240.0 + 1e-9);
}

}  // namespace
}  // namespace fbd::vision
