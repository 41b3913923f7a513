#include <gtest/gtest.h>

#include <algorithm>
#include <utility>
#include <vector>

#include "../support/temp_dir.h"
#include "fbd/core/mapped_memory.h"
#include "fbd/io/frame_blocks.h"
#include "fbd/io/media_reader.h"

namespace fbd::io {
namespace {

using fbd::testing::TempDir;

TEST(FrameBlocks, FramesAreSeparateImagesThatOutliveTheirBlocks) {
  std::vector<cv::Mat> frames;
  {
    FrameBlocks blocks;
    for (int i = 0; i < 30; ++i) frames.push_back(blocks.take(720, 1280, CV_8UC3));
  }
  std::vector<std::pair<const uchar*, const uchar*>> spans;
  for (size_t i = 0; i < frames.size(); ++i) {
    cv::Mat& f = frames[i];
    ASSERT_EQ(f.size(), cv::Size(1280, 720));
    ASSERT_EQ(f.type(), CV_8UC3);
    ASSERT_TRUE(f.isContinuous());
    spans.emplace_back(f.data, f.data + f.total() * f.elemSize());
    f.setTo(cv::Scalar::all(static_cast<double>(i)));
  }
  std::sort(spans.begin(), spans.end());
  for (size_t i = 1; i < spans.size(); ++i) EXPECT_LE(spans[i - 1].second, spans[i].first);
  for (size_t i = 0; i < frames.size(); ++i) {
    double lo = 0, hi = 0;
    cv::minMaxLoc(frames[i].reshape(1), &lo, &hi);
    EXPECT_EQ(lo, static_cast<double>(i));
    EXPECT_EQ(hi, static_cast<double>(i));
  }
  // Small frames are the heap's: a block of them would map pages no frame needs.
  FrameBlocks blocks;
  const cv::Mat small = blocks.take(64, 96, CV_8UC3);
  EXPECT_EQ(small.u->currAllocator, cv::Mat::getStdAllocator());
}

TEST(MappedMemory, HugeBlocksAreReusedAndSmallOnesStartAtZero) {
  const void* first = nullptr;
  {
    cv::Mat m;
    m.allocator = mapped_allocator(PageSize::kHuge);
    m.create(4096, 2048, CV_8UC1);  // 8 MiB
    m.setTo(7);
    first = m.data;
  }
  cv::Mat again;
  again.allocator = mapped_allocator(PageSize::kHuge);
  again.create(4096, 2048, CV_8UC1);
  EXPECT_EQ(static_cast<const void*>(again.data), first)
      << "a released block of the same size is handed out again, its pages already mapped";
  EXPECT_EQ(reinterpret_cast<uintptr_t>(again.data) % (uintptr_t{2} << 20), 0u)
      << "huge pages back only aligned 2 MiB ranges";
  cv::Mat zeros;
  zeros.allocator = mapped_allocator(PageSize::kSmall);
  zeros.create(1000, 1000, CV_8UC1);
  EXPECT_EQ(cv::countNonZero(zeros), 0);
}

// A window the caller keeps (blocks of huge pages) holds the same pixels as
// frames visited one at a time (the heap), upright or turned by the file's
// rotation.
TEST(MediaReader, KeptFramesAreTheVisitedFrames) {
  if (!fbd::testing::have_program("ffmpeg")) GTEST_SKIP() << "ffmpeg CLI not installed";
  TempDir dir;
  const auto upright = dir / "upright.mp4";
  const auto turned = dir / "turned.mp4";
  ASSERT_EQ(fbd::testing::run_quiet("ffmpeg -nostdin -y -f lavfi -i "
                                    "testsrc=size=1280x720:rate=30:duration=0.5 -c:v libx264 "
                                    "-preset ultrafast -pix_fmt yuv420p " +
                                    upright.string()),
            0);
  ASSERT_EQ(fbd::testing::run_quiet("ffmpeg -nostdin -y -i " + upright.string() +
                                    " -c copy -metadata:s:v:0 rotate=90 " + turned.string()),
            0);
  for (const auto& path : {upright, turned}) {
    MediaReader reader(path);
    const std::vector<VideoFrame> kept = reader.read_video();
    std::vector<cv::Mat> visited;
    reader.for_each_frame([&](VideoFrame& f) {
      visited.push_back(f.bgr.clone());
      return true;
    });
    ASSERT_EQ(kept.size(), 15u) << path;
    ASSERT_EQ(visited.size(), kept.size()) << path;
    const cv::Size size = path == turned ? cv::Size(720, 1280) : cv::Size(1280, 720);
    for (size_t i = 0; i < kept.size(); ++i) {
      ASSERT_EQ(kept[i].bgr.size(), size) << path;
      EXPECT_EQ(cv::norm(kept[i].bgr, visited[i], cv::NORM_INF), 0.0) << path << " frame " << i;
    }
  }
}

}  // namespace
}  // namespace fbd::io
