// The whole clip chain on a recording it did not make and knows no distance
// of: a disc bouncing on a textured background, drawn by FFmpeg's geq filter,
// with the bounce's sound (a decaying 1.8 kHz burst) arriving one flight time
// after the contact, muxed by the ffmpeg command line.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>

#include "../support/temp_dir.h"
#include "fbd/clip/clip_chain.h"
#include "fbd/io/media_reader.h"
#include "fbd/vision/optical_flow.h"

namespace fbd::clip {
namespace {

constexpr double kContactS = 0.2013;  // between frames at every rate
constexpr double kDistanceM = 10.0;
constexpr double kSpeedMps = 343.2;

// Disc centre row at time T: in at v_in px/s, out at 2/3 of it, `g` px/s²
// downward on both sides of the contact at tc (a geq expression).
std::string centre_y(double tc, double v_in, double g) {
  const std::string d = "(T-" + std::to_string(tc) + ")";
  const std::string half_g = std::to_string(0.5 * g);
  return "if(lt(T\\," + std::to_string(tc) + ")\\,150+" + std::to_string(v_in) + "*" + d + "+" +
         half_g + "*" + d + "*" + d + "\\,150-" + std::to_string(v_in * 2 / 3) + "*" + d + "+" +
         half_g + "*" + d + "*" + d + ")";
}

// A bounce at `contact_s` whose sound (a decaying 1.8 kHz burst) arrives one
// flight over kDistanceM later, `fps` frames a second for `duration_s`.
// `more` adds to the luminance expression (another body).
void make_bounce_clip(const std::string& path, int fps, double duration_s, double contact_s,
                      double v_in, double g, const std::string& more = "") {
  const std::string lum = "60+20*sin(X/7)*cos(Y/5)+150*clip(12.5-hypot(X-(100+80*T)\\,Y-(" +
                          centre_y(contact_s, v_in, g) + "))\\,0\\,1)" + more;
  const std::string ts = std::to_string(contact_s + kDistanceM / kSpeedMps);
  const std::string burst = "if(gt(t\\," + ts + ")\\,0.6*sin(2*PI*1800*(t-" + ts + "))*exp(-(t-" +
                            ts + ")*80)\\,0)+0.002*sin(2*PI*523*t)";
  const std::string d = std::to_string(duration_s);
  const std::string cmd =
      "ffmpeg -nostdin -y -f lavfi -i \"color=c=black:s=320x240:r=" + std::to_string(fps) +
      ":d=" + d + ",format=gray,geq=lum='" + lum + "'\" -f lavfi -i \"aevalsrc=exprs='" + burst +
      "':s=48000:d=" + d +
      "\" -c:v libx264 -preset ultrafast -crf 12 -pix_fmt yuv420p -c:a aac "
      "-b:a 192k -shortest " +
      path;
  ASSERT_EQ(fbd::testing::run_quiet(cmd), 0) << cmd;
}

class ClipChainTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    ASSERT_TRUE(fbd::testing::have_program("ffmpeg")) << "scripts/install-deps.sh installs ffmpeg";
    dir_ = new fbd::testing::TempDir();
    path_ = (*dir_ / "bounce.mp4").string();
    make_bounce_clip(path_, 240, 0.6, kContactS, 600, 2000);
  }
  static void TearDownTestSuite() {
    delete dir_;
    dir_ = nullptr;
  }

  ClipChainResult run(const ClipChainOptions& o) {
    io::MediaReader reader(path_);
    const io::AudioTrack track = reader.read_audio(48000);
    AutomaticMasks masks;
    auto flow = vision::make_optical_flow({});
    return run_clip_chain(reader, track, masks, *flow, o);
  }

  static fbd::testing::TempDir* dir_;
  static std::string path_;
};
fbd::testing::TempDir* ClipChainTest::dir_ = nullptr;
std::string ClipChainTest::path_;

TEST_F(ClipChainTest, FindsTheContactWithoutADistance) {
  ClipChainOptions o;
  o.speed_of_sound_mps = kSpeedMps;
  o.fps = {240, 30};
  const ClipChainResult r = run(o);
  ASSERT_EQ(r.windows.size(), 1u);
  const ContactWindow& w = r.windows[0];
  EXPECT_EQ(w.prior.kind, PriorKind::kMaxDistance);
  EXPECT_NEAR(w.impact.t_onset_s(), kContactS + kDistanceM / kSpeedMps, 1e-3);
  ASSERT_EQ(w.rates.size(), 2u);
  for (const RateTiming& rate : w.rates) {
    ASSERT_NE(rate.event(), nullptr) << rate.fps << " fps: " << rate.choice.reason;
    const double error_ms = 1e3 * (rate.event()->t_video_s - kContactS);
    std::printf("%d fps: contact error %.3f ms\n", rate.fps, error_ms);
    EXPECT_LT(std::abs(error_ms), rate.fps == 240 ? 1.0 : 4.0) << rate.fps;
    // The depth the delay gives, with no distance put in.
    const double depth_m = (w.impact.t_onset_s() - rate.event()->t_video_s) * kSpeedMps;
    EXPECT_NEAR(depth_m, kDistanceM, rate.fps == 240 ? 0.5 : 1.5) << rate.fps;
  }
  EXPECT_FALSE(w.masks.masks.empty());

  // Handed over window by window: the same contact, nothing kept.
  io::MediaReader reader(path_);
  const io::AudioTrack track = reader.read_audio(48000);
  AutomaticMasks masks;
  auto flow = vision::make_optical_flow({});
  std::vector<double> handed;
  const ClipChainResult streamed = run_clip_chain(
      reader, track, masks, *flow, o, [&](ContactWindow&& cw, const ClipChainResult& so_far) {
        EXPECT_EQ(so_far.groups, 1);
        EXPECT_FALSE(so_far.onsets.empty());
        ASSERT_NE(cw.rates[0].event(), nullptr);
        handed.push_back(cw.rates[0].event()->t_video_s);
      });
  EXPECT_TRUE(streamed.windows.empty());
  ASSERT_EQ(handed.size(), 1u);
  EXPECT_DOUBLE_EQ(handed[0], w.rates[0].event()->t_video_s);
}

TEST_F(ClipChainTest, AKnownDistanceGivesTheSameContactAndAWrongOneIsNamed) {
  ClipChainOptions o;
  o.speed_of_sound_mps = kSpeedMps;
  o.fps = {240};
  o.distance_m = kDistanceM;
  const ClipChainResult right = run(o);
  ASSERT_EQ(right.windows.size(), 1u);
  const RateTiming& r = right.windows[0].rates[0];
  ASSERT_NE(r.event(), nullptr) << r.choice.reason;
  EXPECT_LT(std::abs(r.event()->t_video_s - kContactS), 1e-3);

  // 20 m more puts the expected contact 58 ms before the real one: the
  // detection is seen and refused, and the warning says by how much.
  o.distance_m = kDistanceM + 20.0;
  const ClipChainResult wrong = run(o);
  ASSERT_EQ(wrong.windows.size(), 1u);
  EXPECT_EQ(wrong.windows[0].rates[0].event(), nullptr);
  ASSERT_FALSE(wrong.warnings.empty());
  EXPECT_NE(wrong.warnings[0].find("outside the known-distance prior"), std::string::npos)
      << wrong.warnings[0];
  EXPECT_NE(wrong.warnings[0].find("+58"), std::string::npos) << wrong.warnings[0];
}

// A 15 fps phone: the default 0.15 s on each side of the prior would hold two
// frames a side. The window widens to hold enough of the source's own frames.
TEST(ClipChainLowRateTest, A15FpsSourceWidensItsWindowInsteadOfSkippingIt) {
  ASSERT_TRUE(fbd::testing::have_program("ffmpeg")) << "scripts/install-deps.sh installs ffmpeg";
  fbd::testing::TempDir dir;
  const std::string path = (dir / "bounce15.mp4").string();
  const double contact_s = 0.6333;  // between frames 9 and 10
  make_bounce_clip(path, 15, 1.4, contact_s, 150, 250);
  io::MediaReader reader(path);
  const io::AudioTrack track = reader.read_audio(48000);
  AutomaticMasks masks;
  auto flow = vision::make_optical_flow({});
  ClipChainOptions o;
  o.speed_of_sound_mps = kSpeedMps;
  o.distance_m = kDistanceM;
  const ClipChainResult r = run_clip_chain(reader, track, masks, *flow, o);
  ASSERT_EQ(r.windows.size(), 1u) << (r.warnings.empty() ? "" : r.warnings[0]);
  const ContactWindow& w = r.windows[0];
  EXPECT_GE(w.frames.size(), 2u * static_cast<size_t>(o.timing.side_frames));
  ASSERT_EQ(w.rates.size(), 1u);
  EXPECT_EQ(w.rates[0].fps, 15);
  ASSERT_NE(w.rates[0].event(), nullptr) << w.rates[0].choice.reason;
  const double error_ms = 1e3 * (w.rates[0].event()->t_video_s - contact_s);
  std::printf("15 fps: contact error %.3f ms\n", error_ms);
  EXPECT_LT(std::abs(error_ms), 0.5e3 / 15);  // within half a frame
}

// The fastest body in view is not always the one that sounded: a disc
// slides across above the bouncing one at more than twice its speed and
// never changes its motion. Where no rate finds a contact on it, the chain
// times the other moving body.
TEST(ClipChainBodiesTest, TheBodyThatShowsTheContactIsTimedWhenTheFastestShowsNone) {
  ASSERT_TRUE(fbd::testing::have_program("ffmpeg")) << "scripts/install-deps.sh installs ffmpeg";
  fbd::testing::TempDir dir;
  const std::string path = (dir / "two_bodies.mp4").string();
  const std::string slider = "+150*clip(12.5-hypot(X-(20+700*T)\\,Y-60)\\,0\\,1)";
  make_bounce_clip(path, 240, 0.6, kContactS, 300, 1000, slider);
  auto run = [&](int max_bodies) {
    io::MediaReader reader(path);
    const io::AudioTrack track = reader.read_audio(48000);
    vision::MovingRegionOptions region;
    region.max_bodies = max_bodies;
    AutomaticMasks masks(region);
    auto flow = vision::make_optical_flow({});
    ClipChainOptions o;
    o.speed_of_sound_mps = kSpeedMps;
    o.fps = {240};
    return run_clip_chain(reader, track, masks, *flow, o);
  };
  const ClipChainResult fastest_only = run(1);
  ASSERT_EQ(fastest_only.windows.size(), 1u);
  EXPECT_EQ(fastest_only.windows[0].rates[0].event(), nullptr) << "the slider has no contact";
  EXPECT_EQ(fastest_only.windows[0].body, 0u);

  const ClipChainResult r = run(vision::MovingRegionOptions{}.max_bodies);
  ASSERT_EQ(r.windows.size(), 1u);
  const ContactWindow& w = r.windows[0];
  EXPECT_EQ(w.body, 1u);
  ASSERT_FALSE(r.warnings.empty());
  EXPECT_NE(r.warnings.back().find("timed on moving body 2"), std::string::npos)
      << r.warnings.back();
  for (const std::string& warning : fastest_only.warnings)
    EXPECT_EQ(warning.find("moving body"), std::string::npos) << warning;
  EXPECT_TRUE(w.masks.other_bodies.empty()) << "the window keeps the timed body's masks only";
  ASSERT_NE(w.rates[0].event(), nullptr) << w.rates[0].choice.reason;
  const double error_ms = 1e3 * (w.rates[0].event()->t_video_s - kContactS);
  std::printf("240 fps, second body: contact error %.3f ms\n", error_ms);
  EXPECT_LT(std::abs(error_ms), 1.0);
  // The masks are the bouncing disc's: below the slider's row.
  ASSERT_GT(w.masks.found_frames, 0);
  EXPECT_GT(w.masks.union_box.y, 75);
}

}  // namespace
}  // namespace fbd::clip
