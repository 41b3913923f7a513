// Which pictures each frame was predicted from, from the decoder's B flags.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "fbd/core/error.h"
#include "fbd/vision/reference_span.h"

namespace fbd::vision {
namespace {

TEST(ReferenceSpan, BFramesReachToTheNearestOtherFramesOnEachSide) {
  // B B P B B B P B, 10 ms apart: the window starts and ends inside a group.
  const std::vector<double> t = {0.00, 0.01, 0.02, 0.03, 0.04, 0.05, 0.06, 0.07};
  const std::vector<bool> b = {true, true, false, true, true, true, false, true};
  const std::vector<ReferenceSpan> s = reference_spans(t, b);
  ASSERT_EQ(s.size(), t.size());
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_EQ(s[0].from_s, -inf);
  EXPECT_DOUBLE_EQ(s[0].to_s, 0.02);
  EXPECT_FALSE(s[2].bidirectional());
  EXPECT_FALSE(s[6].bidirectional());
  for (int i : {3, 4, 5}) {
    EXPECT_DOUBLE_EQ(s[i].from_s, 0.02) << i;
    EXPECT_DOUBLE_EQ(s[i].to_s, 0.06) << i;
  }
  EXPECT_DOUBLE_EQ(s[7].from_s, 0.06);
  EXPECT_EQ(s[7].to_s, inf);
}

TEST(ReferenceSpan, CoversOnlyAContactBetweenItsReferences) {
  ReferenceSpan s;
  EXPECT_FALSE(s.covers(0.0, 1.0));  // predicted from the past alone
  s.from_s = 0.02;
  s.to_s = 0.06;
  EXPECT_TRUE(s.covers(0.03, 0.04));
  EXPECT_TRUE(s.covers(0.02, 0.03));   // a split at a reference still lies inside
  EXPECT_FALSE(s.covers(0.05, 0.07));  // the contact may lie past the later reference
  EXPECT_FALSE(s.covers(0.00, 0.03));
}

TEST(ReferenceSpan, NeedsOneFlagPerFrame) {
  EXPECT_THROW(reference_spans({0.0, 0.01}, {true}), Error);
}

}  // namespace
}  // namespace fbd::vision
