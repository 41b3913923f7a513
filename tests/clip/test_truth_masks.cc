// Truth masks as a mask source: the body whose sound the window is built
// around, at the window's frame times, brought to the frame's size.
#include <gtest/gtest.h>

#include <opencv2/core.hpp>

#include "../support/temp_dir.h"
#include "fbd/clip/truth_masks.h"
#include "fbd/core/error.h"
#include "fbd/io/h5_store.h"

namespace fbd::clip {
namespace {

namespace fs = std::filesystem;

// Four truth frames at 100 fps, 20 × 40 labels: body 0 (label 1) a 2 × 3
// block at x = 2 + frame, body 1 (label 2) a 4 × 4 block at x = 30.
fs::path write_masks(const fs::path& dir) {
  const fs::path file = dir / "clip_mask.h5";
  std::vector<uint8_t> labels(4 * 20 * 40, 0);
  for (int f = 0; f < 4; ++f) {
    uint8_t* plane = labels.data() + static_cast<size_t>(f) * 20 * 40;
    for (int y = 5; y < 7; ++y)
      for (int x = 2 + f; x < 5 + f; ++x) plane[y * 40 + x] = 1;
    for (int y = 10; y < 14; ++y)
      for (int x = 30; x < 34; ++x) plane[y * 40 + x] = 2;
  }
  io::H5Store store = io::H5Store::create(file);
  store.write<double>("/t_s", {0.0, 0.01, 0.02, 0.03}, {4});
  store.write<uint8_t>("/mask", labels, {4, 20, 40});
  store.commit();
  return file;
}

FrameWindow window_at(const std::vector<double>& t_s, cv::Size size) {
  FrameWindow w;
  w.t_s = t_s;
  for (size_t i = 0; i < t_s.size(); ++i) w.bgr.push_back(cv::Mat::zeros(size, CV_8UC3));
  return w;
}

std::vector<io::TruthEvent> events() {
  io::TruthEvent main, other;
  main.body = 0, main.audible = true, main.t_audio_arrival_s = 0.5;
  other.body = 1, other.audible = true, other.t_audio_arrival_s = 0.9;
  return {main, other};
}

TEST(TruthMasks, FollowTheBodyHeardAtTheOnsetAtTheWindowsFrameTimes) {
  testing::TempDir dir;
  const TruthMasks source(write_masks(dir.path()), events());
  ContactPrior prior;
  prior.t_onset_s = 0.51;
  // The third frame's time has no truth frame; the last is within 0.1 ms.
  const auto region = source.masks(window_at({0.0, 0.01, 0.015, 0.03005}, {40, 20}), prior);
  ASSERT_EQ(region.masks.size(), 4u);
  EXPECT_EQ(region.found_frames, 3);
  EXPECT_TRUE(region.masks[2].empty());
  EXPECT_EQ(region.boxes[0], cv::Rect(2, 5, 3, 2));
  EXPECT_EQ(region.boxes[1], cv::Rect(3, 5, 3, 2));
  EXPECT_EQ(region.boxes[3], cv::Rect(5, 5, 3, 2));
  EXPECT_EQ(region.union_box, cv::Rect(2, 5, 6, 2));
  EXPECT_EQ(cv::countNonZero(region.masks[0]), 6);
  EXPECT_EQ(region.masks[0].at<uint8_t>(5, 2), 255);

  // The other body's sound: its masks.
  prior.t_onset_s = 0.905;
  const auto other = source.masks(window_at({0.0, 0.01}, {40, 20}), prior);
  EXPECT_EQ(other.boxes[0], cv::Rect(30, 10, 4, 4));
  // No sound near the onset: the main object. Frames twice the size: masks too.
  prior.t_onset_s = 2.0;
  const auto scaled = source.masks(window_at({0.0}, {80, 40}), prior);
  EXPECT_EQ(scaled.boxes[0], cv::Rect(4, 10, 6, 4));
  EXPECT_EQ(scaled.masks[0].size(), cv::Size(80, 40));
}

TEST(TruthMasks, AMissingOrMalformedFileIsAnInputError) {
  testing::TempDir dir;
  EXPECT_THROW(TruthMasks(dir.path() / "none.h5", events()), Error);
  io::H5Store store = io::H5Store::create(dir.path() / "flat.h5");
  store.write<double>("/t_s", {0.0, 0.01}, {2});
  store.write<uint8_t>("/mask", std::vector<uint8_t>(10, 0), {10});
  store.commit();
  EXPECT_THROW(TruthMasks(dir.path() / "flat.h5", events()), Error);
}

}  // namespace
}  // namespace fbd::clip
