#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <opencv2/imgproc.hpp>
#include <set>

#include "../support/temp_dir.h"
#include "fbd/core/error.h"
#include "fbd/dataset/build_config.h"
#include "fbd/dataset/chain_settings.h"
#include "fbd/dataset/label_overrides.h"
#include "fbd/dataset/pairs.h"
#include "fbd/dataset/splits.h"
#include "fbd/dataset/store_schema.h"

namespace fbd::dataset {
namespace {

TEST(Splits, ByRecordingDeterministicAndManifestWins) {
  std::vector<io::ManifestEntry> e(200);
  for (size_t i = 0; i < e.size(); ++i) e[i].clip_id = "c" + std::to_string(i);
  e[3].split = "test";
  const auto a = assign_splits(e, 0.8, 1), b = assign_splits(e, 0.8, 1);
  EXPECT_EQ(a, b);
  EXPECT_EQ(a[3], Split::kTest);
  const double train = std::count(a.begin(), a.end(), Split::kTrain) / 200.0;
  EXPECT_NEAR(train, 0.8, 0.08);
  // Adding clips never moves existing ones.
  e.push_back(io::ManifestEntry{});
  e.back().clip_id = "new";
  const auto c = assign_splits(e, 0.8, 1);
  for (size_t i = 0; i < a.size(); ++i) EXPECT_EQ(a[i], c[i]);
  EXPECT_NE(assign_splits(e, 0.8, 2), c);
  // A split the store has no place for is the manifest's error, named by clip.
  e[5].split = "val";
  try {
    assign_splits(e, 0.8, 1);
    ADD_FAILURE() << "a 'val' split was accepted";
  } catch (const Error& x) {
    EXPECT_NE(std::string(x.what()).find("c5"), std::string::npos) << x.what();
  }
}

// The recordings of one named scene land on one side, so a test scene's
// appearance is never learnt; the manifest's split still wins.
TEST(Splits, TheRecordingsOfOneSceneShareASide) {
  std::vector<io::ManifestEntry> e(120);
  for (size_t i = 0; i < e.size(); ++i) {
    e[i].clip_id = "c" + std::to_string(i);
    e[i].scene = "s" + std::to_string(i / 6);  // 20 scenes of 6 recordings
  }
  const auto a = assign_splits(e, 0.5, 3);
  int test_scenes = 0;
  for (size_t i = 0; i < e.size(); i += 6) {
    for (size_t k = 1; k < 6; ++k) EXPECT_EQ(a[i + k], a[i]) << e[i].scene;
    test_scenes += a[i] == Split::kTest;
  }
  EXPECT_GT(test_scenes, 2);  // not all on one side
  EXPECT_LT(test_scenes, 18);
  e[0].split = a[0] == Split::kTest ? "train" : "test";
  EXPECT_NE(assign_splits(e, 0.5, 3)[0], a[0]);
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

// Found by fuzz_overrides: a coordinate of 2.8e127 was cast to int, which is
// undefined behaviour (UBSan stopped the run); huge ones now name the cell.
TEST(BoxOverrides, CoordinatesBeyondAnyFrameAreInputErrors) {
  fbd::testing::TempDir dir;
  for (const char* column : {"x", "width"}) {
    const auto path = dir / (std::string("boxes_") + column + ".csv");
    std::ofstream(path) << "clip_id,t_video_s,x,y,width,height\n"
                        << "ball,1.0,10,20,30,40\n"
                        << "ball,1.5," << (column == std::string("x") ? "2.8e127" : "12") << ",22,"
                        << (column == std::string("x") ? "28" : "-3e9") << ",38\n";
    try {
      read_box_overrides(path);
      ADD_FAILURE() << "no error for " << path;
    } catch (const Error& e) {
      const std::string what = e.what();
      EXPECT_EQ(e.kind(), ErrorKind::kInput);
      EXPECT_NE(what.find(path.filename().string()), std::string::npos) << what;
      EXPECT_NE(what.find("line 3, column '" + std::string(column) + "'"), std::string::npos)
          << what;
      EXPECT_NE(what.find("beyond +-1000000"), std::string::npos) << what;
    }
  }
  std::ofstream(dir / "fine.csv") << "clip_id,t_video_s,x,y,width,height\nball,1.0,-5,20,30,40\n";
  EXPECT_EQ(read_box_overrides(dir / "fine.csv").at("ball").at(0).x, -5);
}

// The build settings a store carries go through toml11 too (see
// Rig.TextThatIsNotUtf8IsAnInputError): bad bytes are refused before it.
TEST(BuildConfig, SettingsThatAreNotUtf8AreAnInputError) {
  EXPECT_EQ(read_build_config("seed = 7\n", "store.h5").seed, 7u);
  try {
    read_build_config("out = 'runs'\n'\xDB' = 1\n", "store.h5");
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kInput);
    EXPECT_NE(std::string(e.what()).find("store.h5: not UTF-8 text (byte 14)"), std::string::npos)
        << e.what();
  }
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
        +[](BuildConfig& b) { b.event_max_offset_s = 0; },
        +[](BuildConfig& b) { b.onset_highpass = "auto"; }}) {
    BuildConfig bad = c;
    set(bad);
    EXPECT_THROW(validate(bad), Error);
  }
}

TEST(StoreSchema, FlowQuantisesToSixtyFourthsOfAPixelAndSaturates) {
  cv::Mat flow(2, 2, CV_32FC2);
  flow.at<cv::Vec2f>(0, 0) = {0.01f, -0.02f};
  flow.at<cv::Vec2f>(0, 1) = {3.14159f, -7.5f};
  flow.at<cv::Vec2f>(1, 0) = {600.0f, -600.0f};  // beyond the range
  flow.at<cv::Vec2f>(1, 1) = {0.0f, 511.0f};
  const cv::Mat q = schema::quantise_flow(flow);
  ASSERT_EQ(q.type(), CV_16SC2);
  const cv::Mat back = schema::dequantise_flow(q);
  ASSERT_EQ(back.type(), CV_32FC2);
  for (const cv::Point p : {cv::Point(0, 0), cv::Point(1, 0), cv::Point(1, 1)})
    for (int c = 0; c < 2; ++c)
      EXPECT_NEAR(back.at<cv::Vec2f>(p)[c], flow.at<cv::Vec2f>(p)[c], 0.5 / 64 + 1e-6);
  EXPECT_NEAR(back.at<cv::Vec2f>(0, 1)[0], 3.14159f, 0.5 / 64);
  EXPECT_FLOAT_EQ(back.at<cv::Vec2f>(1, 0)[0], 32767 / 64.0f);
  EXPECT_FLOAT_EQ(back.at<cv::Vec2f>(1, 0)[1], -32768 / 64.0f);
}

}  // namespace
}  // namespace fbd::dataset
