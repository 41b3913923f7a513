#include "fbd/io/truth.h"

#include <gtest/gtest.h>

#include "../support/temp_dir.h"
#include "fbd/core/atomic_file.h"

namespace fbd::io {
namespace {

ClipTruth small_truth() {
  ClipTruth t;
  t.entry.clip_id = "clip00000";
  t.entry.video = "clips/clip00000.mov";
  t.entry.distance_m = 4.5;
  t.fps = 30;
  t.width = 320;
  t.height = 180;
  t.readout_s = 0.004;
  t.exposure_s = 1.0 / 60;
  t.frames.push_back({0.0, {10, 20, 5, 6}, true});
  return t;
}

TEST(Truth, ShakeAndClutterAreWrittenOnlyWhenSetAndReadBack) {
  fbd::testing::TempDir dir;
  // A still, plain clip: no keys for them, so such files keep their bytes.
  write_truth(dir / "still.json", small_truth());
  const std::string text = read_text_file(dir / "still.json");
  EXPECT_EQ(text.find("shake_px"), std::string::npos);
  EXPECT_EQ(text.find("clutter"), std::string::npos);
  const ClipTruth still = read_truth(dir / "still.json");
  EXPECT_EQ(still.shake_px, 0.0);
  EXPECT_FALSE(still.clutter);
  EXPECT_EQ(still.fps, 30);
  EXPECT_EQ(still.exposure_s, 1.0 / 60);

  ClipTruth t = small_truth();
  t.shake_px = 2.5;
  t.clutter = true;
  write_truth(dir / "shaken.json", t);
  const ClipTruth back = read_truth(dir / "shaken.json");
  EXPECT_EQ(back.shake_px, 2.5);
  EXPECT_TRUE(back.clutter);
  EXPECT_EQ(back.frames.at(0).bbox, (std::array<int, 4>{10, 20, 5, 6}));
}

// A resumed simulation rebuilds its manifest rows from the truth files, so
// the anchor hint must come back from them.
TEST(Truth, TheAnchorHintIsWrittenOnlyWhenSetAndReadBack) {
  fbd::testing::TempDir dir;
  write_truth(dir / "plain.json", small_truth());
  EXPECT_EQ(read_text_file(dir / "plain.json").find("anchor_azimuth_deg"), std::string::npos);
  EXPECT_FALSE(read_truth(dir / "plain.json").entry.anchor_azimuth_deg);
  ClipTruth t = small_truth();
  t.entry.anchor_azimuth_deg = -2.3;
  t.entry.anchor_elevation_deg = 4.6;
  write_truth(dir / "hinted.json", t);
  const ClipTruth back = read_truth(dir / "hinted.json");
  ASSERT_TRUE(back.entry.anchor_azimuth_deg && back.entry.anchor_elevation_deg);
  EXPECT_EQ(*back.entry.anchor_azimuth_deg, -2.3);
  EXPECT_EQ(*back.entry.anchor_elevation_deg, 4.6);
}

}  // namespace
}  // namespace fbd::io
