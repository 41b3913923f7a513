// The video event stage on a clip made by another tool: a disc bouncing
// under gravity, drawn with sub-pixel edges by FFmpeg's geq filter, encoded
// with libx264 by the ffmpeg command line and read back with our reader.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "../support/temp_dir.h"
#include "fbd/io/media_reader.h"
#include "fbd/vision/encoder_repeats.h"
#include "fbd/vision/video_events.h"

namespace fbd::vision {
namespace {

// Disc centre (px) at time T (s), as a geq expression: in at 600 px/s, out
// at 400 px/s, 2000 px/s² downward on both sides of the contact at tc.
std::string centre_y(double tc) {
  const std::string d = "(T-" + std::to_string(tc) + ")";
  return "if(lt(T\\," + std::to_string(tc) + ")\\,150+600*" + d + "+1000*" + d + "*" + d +
         "\\,150-400*" + d + "+1000*" + d + "*" + d + ")";
}

TEST(FfmpegClipTest, BounceDrawnByTheFfmpegCommandLine) {
  if (!fbd::testing::have_program("ffmpeg")) GTEST_SKIP() << "ffmpeg CLI not installed";
  fbd::testing::TempDir dir;
  const double tc = 0.2013;  // between frames at 240 and at 30 fps
  const auto path = dir / "bounce.mp4";
  // A textured background (60 ± 20) and a disc of radius 12 px at 210,
  // antialiased over one pixel.
  const std::string lum = "60+20*sin(X/7)*cos(Y/5)+150*clip(12.5-hypot(X-(100+80*T)\\,Y-(" +
                          centre_y(tc) + "))\\,0\\,1)";
  const std::string cmd =
      "ffmpeg -nostdin -y -f lavfi -i "
      "\"color=c=black:s=320x240:r=240:d=0.45,format=gray,geq=lum='" +
      lum + "'\" -c:v libx264 -preset ultrafast -crf 10 -pix_fmt yuv420p " + path.string();
  ASSERT_EQ(fbd::testing::run_quiet(cmd), 0) << cmd;

  const std::vector<io::VideoFrame> decoded = io::MediaReader(path).read_video();
  ASSERT_GE(decoded.size(), 100u);
  std::vector<ObjectFrame> all;
  for (const auto& f : decoded) {
    ObjectFrame o;
    o.bgr = f.bgr;
    o.t_s = f.t_s;
    cv::Mat gray;
    cv::cvtColor(f.bgr, gray, cv::COLOR_BGR2GRAY);
    o.mask = gray > 140;  // about half-way up the disc's edge
    all.push_back(o);
  }
  for (const auto& [step, bound_ms] : {std::pair{1, 0.25}, std::pair{8, 1.0}}) {
    std::vector<ObjectFrame> frames;
    for (size_t k = 0; k < all.size(); k += step) frames.push_back(all[k]);
    VideoEventOptions o;
    o.fine.masks_exact = true;  // thresholded masks of a drawn disc
    const VideoEventResult r = detect_video_events(frames, o);
    ASSERT_EQ(r.events.size(), 1u) << "every " << step << " frames: " << r.reason;
    const double error_ms = 1e3 * (r.events[0].t_video_s - tc);
    std::printf("every %d frames: error %.3f ms\n", step, error_ms);
    EXPECT_LT(std::abs(error_ms), bound_ms) << "every " << step;
    EXPECT_FALSE(r.events[0].rests_after);
  }
}

// What encoder_repeats.h is for: libx264 at a common quality codes the
// macroblocks of a faint, slow disc (20 levels over its ground, 0.2 px a
// frame) as skipped, so the decoded frames show it bit-identical to the
// frame before for runs of frames while it moves. A bright disc moving
// 2 px a frame at a high quality is coded in every frame.
TEST(FfmpegClipTest, X264CopiesAFaintSlowBodyFromTheFrameBefore) {
  ASSERT_TRUE(fbd::testing::have_program("ffmpeg")) << "scripts/install-deps.sh installs ffmpeg";
  fbd::testing::TempDir dir;
  auto copies_in = [&](const std::string& name, double contrast, double v_px_s,
                       const std::string& quality) {
    const auto path = dir / name;
    const std::string y = "(150+" + std::to_string(v_px_s) + "*(T-0.2))";
    const std::string lum = "60+20*sin(X/7)*cos(Y/5)+" + std::to_string(contrast) +
                            "*clip(8.5-hypot(X-(100+10*T)\\,Y-" + y + ")\\,0\\,1)";
    const std::string cmd =
        "ffmpeg -nostdin -y -f lavfi -i "
        "\"color=c=black:s=320x240:r=240:d=0.4,format=gray,geq=lum='" +
        lum + "'\" -c:v libx264 -preset veryfast -threads 1 " + quality + " -pix_fmt yuv420p " +
        path.string();
    EXPECT_EQ(fbd::testing::run_quiet(cmd), 0) << cmd;
    const std::vector<io::VideoFrame> decoded = io::MediaReader(path).read_video();
    std::vector<ObjectFrame> frames;
    for (const auto& f : decoded) {
      ObjectFrame o;
      o.bgr = f.bgr;
      o.t_s = f.t_s;
      o.mask = cv::Mat::zeros(f.bgr.size(), CV_8UC1);
      cv::circle(o.mask,
                 cv::Point(static_cast<int>(100 + 10 * f.t_s),
                           static_cast<int>(150 + v_px_s * (f.t_s - 0.2))),
                 9, 255, cv::FILLED);
      frames.push_back(o);
    }
    EXPECT_GE(frames.size(), 90u);
    const std::vector<bool> copied = copied_frames(frames);
    return static_cast<int>(std::count(copied.begin(), copied.end(), true));
  };
  const int faint = copies_in("faint.mp4", 20, 50, "-crf 24");
  const int bright = copies_in("bright.mp4", 150, 480, "-crf 10");
  std::printf("frames copied: %d of the faint slow disc's, %d of the bright fast one's\n", faint,
              bright);
  EXPECT_GE(faint, 4);
  EXPECT_EQ(bright, 0);
}

}  // namespace
}  // namespace fbd::vision
