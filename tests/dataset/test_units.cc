#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/imgproc.hpp>
#include <set>

#include "fbd/core/error.h"
#include "fbd/dataset/build_config.h"
#include "fbd/dataset/decimation.h"
#include "fbd/dataset/label_overrides.h"
#include "fbd/dataset/moving_region.h"
#include "fbd/dataset/pairs.h"
#include "fbd/dataset/splits.h"

namespace fbd::dataset {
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

TEST(Splits, ByRecordingDeterministicAndManifestWins) {
  std::vector<io::ManifestEntry> e(200);
  for (size_t i = 0; i < e.size(); ++i) e[i].clip_id = "c" + std::to_string(i);
  e[3].split = "test";
  const auto a = assign_splits(e, 0.8, 1), b = assign_splits(e, 0.8, 1);
  EXPECT_EQ(a, b);
  EXPECT_EQ(a[3], "test");
  const double train = std::count(a.begin(), a.end(), "train") / 200.0;
  EXPECT_NEAR(train, 0.8, 0.08);
  // Adding clips never moves existing ones.
  e.push_back(io::ManifestEntry{});
  e.back().clip_id = "new";
  const auto c = assign_splits(e, 0.8, 1);
  for (size_t i = 0; i < a.size(); ++i) EXPECT_EQ(a[i], c[i]);
  EXPECT_NE(assign_splits(e, 0.8, 2), c);
}

TEST(Pairs, FramesNearTheCollision) {
  const auto f = sample_pair_frames(72, 36, 12, 20, 7);
  ASSERT_EQ(f.size(), 20u);
  for (int x : f) EXPECT_TRUE(x >= 24 && x <= 48 && x >= 1);
  EXPECT_EQ(sample_pair_frames(72, 36, 12, 20, 7), f);
}

TEST(BoxOverrides, InterpolatesBetweenHandDrawnBoxes) {
  const std::vector<ObjectBox> boxes = {{0.0, 10, 20, 30, 40}, {1.0, 110, 20, 50, 40}};
  const ObjectBox mid = box_at(boxes, 0.25);
  EXPECT_EQ(mid.x, 35);
  EXPECT_EQ(mid.width, 35);
  EXPECT_EQ(box_at(boxes, -1.0).x, 10);
  EXPECT_EQ(box_at(boxes, 2.0).x, 110);
}

TEST(BuildConfig, RejectsImpossibleValues) {
  BuildConfig c;
  c.manifest = "m.csv";
  c.out = "out";
  EXPECT_NO_THROW(validate(c));
  EXPECT_EQ(parse_shard("2/4"), std::make_pair(2, 4));
  EXPECT_THROW(parse_shard("4/4"), Error);
  EXPECT_THROW(parse_shard("x"), Error);
  c.crop_size = 100;
  EXPECT_THROW(validate(c), Error);
  c.crop_size = 128;
  c.fps_variants = {240, 0};
  EXPECT_THROW(validate(c), Error);
  c.fps_variants = {240};
  for (auto set :
       {+[](BuildConfig& b) { b.event_track = "kalman"; },
        +[](BuildConfig& b) { b.event_fit = "cubic"; }, +[](BuildConfig& b) { b.flow = "lucas"; },
        +[](BuildConfig& b) { b.event_side_frames = -1; },
        +[](BuildConfig& b) { b.event_max_offset_s = 0; }}) {
    BuildConfig bad = c;
    set(bad);
    EXPECT_THROW(validate(bad), Error);
  }
}

}  // namespace
}  // namespace fbd::dataset
