// fbd-measure's library on simulated recordings: the physics method lands
// near the truth with no model and no distance, the rig's offset enters as
// it should, and bad input is refused with the file's name.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <set>

#include "../support/config_keys.h"
#include "../support/error_message.h"
#include "../support/temp_dir.h"
#include "fbd/core/atomic_file.h"
#include "fbd/core/config_text.h"
#include "fbd/core/error.h"
#include "fbd/core/log.h"
#include "fbd/infer/calibrate.h"
#include "fbd/infer/measure.h"
#include "fbd/infer/scene_depth.h"
#include "fbd/io/audio_file.h"
#include "fbd/io/manifest.h"
#include "fbd/io/media_reader.h"
#include "fbd/io/media_writer.h"
#include "fbd/io/rig.h"
#include "fbd/io/truth.h"
#include "fbd/sim/dataset_writer.h"
#include "fbd/sim/sim_config.h"

namespace fbd::infer {
namespace {
namespace fs = std::filesystem;

using fbd::testing::message_of;

class MeasureTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    log::set_level(log::Level::kError);
    root_ = new fs::path(fs::temp_directory_path() / ("fbd_measure_" + std::to_string(::getpid())));
    fs::remove_all(*root_);
    sim::SimulationConfig s = sim::simulation_profile("tiny");
    s.out = *root_ / "day";
    s.clips = 6;
    s.distance_max_m = 15.0;
    s.human_motion_share = 0;
    s.multi_collision_share = 0;
    ASSERT_TRUE(sim::simulate_dataset(s).failed.empty());
  }
  static void TearDownTestSuite() {
    if (!std::getenv("FBD_KEEP_TEST_FILES")) fs::remove_all(*root_);
    delete root_;
  }
  static std::vector<std::pair<fs::path, io::ClipTruth>> clips() {
    std::vector<std::pair<fs::path, io::ClipTruth>> out;
    const io::Manifest manifest = io::read_manifest(*root_ / "day" / "manifest.csv");
    for (const auto& e : manifest.entries)
      out.emplace_back(manifest.resolve(e.video),
                       io::read_truth(*root_ / "day" / "truth" / (e.clip_id + ".json")));
    return out;
  }
  // The truth's audible event whose sound arrives nearest `t_audio_s`.
  static const io::TruthEvent* heard_nearest(const io::ClipTruth& truth, double t_audio_s) {
    const io::TruthEvent* best = nullptr;
    for (const auto& e : truth.events)
      if (e.audible && (!best || std::abs(e.t_audio_arrival_s - t_audio_s) <
                                     std::abs(best->t_audio_arrival_s - t_audio_s)))
        best = &e;
    return best;
  }
  static fs::path* root_;
};
fs::path* MeasureTest::root_ = nullptr;

// Without calibration the depths carry a constant bias (the onset detector
// finds an onset a little after the sound's first arrival, and the device's
// offset is unknown); calibration at a known distance absorbs it. Around it
// the depths agree with the truth. An onset far from every true arrival (the
// detector fired in the ringing of an earlier sound) puts its depth off by
// that error whatever the video does: such events are the onset detector's,
// and at most one of them may give a depth.
TEST_F(MeasureTest, PhysicsLandsNearTheTruthAt240And30Fps) {
  for (int fps : {240, 30}) {
    std::vector<double> errors;
    int early_or_late_onsets = 0;
    for (const auto& [clip, truth] : clips()) {
      MeasureConfig c;
      c.clip = clip;
      c.fps = {fps};
      const Measurement m = measure(c, false);
      EXPECT_EQ(m.offset_source, "none (assumed 0)");
      for (const MeasuredEvent& e : m.events) {
        ASSERT_EQ(e.method, "physics");
        ASSERT_TRUE(e.depth_m && e.t_video_s && e.t_audio_s);
        EXPECT_LT(*e.t_video_s, *e.t_audio_s);
        const io::TruthEvent* heard = heard_nearest(truth, *e.t_audio_s);
        ASSERT_NE(heard, nullptr);
        if (std::abs(heard->t_audio_arrival_s - *e.t_audio_s) > 0.003) {
          ++early_or_late_onsets;
          continue;
        }
        errors.push_back(*e.depth_m - heard->distance_m);
      }
    }
    EXPECT_LE(early_or_late_onsets, 1) << fps << " fps";
    ASSERT_GE(errors.size(), 4u) << fps << " fps: too few impacts measured";
    std::sort(errors.begin(), errors.end());
    const double bias = errors[errors.size() / 2];
    EXPECT_LT(std::abs(bias), 1.5) << fps << " fps";
    std::vector<double> spread;
    for (double e : errors) spread.push_back(std::abs(e - bias));
    std::sort(spread.begin(), spread.end());
    EXPECT_LT(spread[spread.size() / 2], 0.5) << fps << " fps";
  }
}

TEST_F(MeasureTest, TheRigsOffsetAndTemperatureEnterTheDepth) {
  testing::TempDir tmp;
  const fs::path clip = clips().front().first;
  MeasureConfig c;
  c.clip = clip;
  const Measurement plain = measure(c, false);
  ASSERT_FALSE(plain.events.empty());
  io::Rig rig;
  rig.has_av_offset = true;
  rig.av_offset_s = 0.004;
  rig.av_offset_spread_s = 0.001;
  rig.temperature_c = 35;
  io::write_rig(tmp / "rig.toml", rig);
  c.rig = tmp / "rig.toml";
  const Measurement calibrated = measure(c, false);
  EXPECT_EQ(calibrated.offset_source, "rig");
  EXPECT_EQ(calibrated.temperature_source, "rig");
  const double v = calibrated.speed_of_sound_mps;
  EXPECT_GT(v, plain.speed_of_sound_mps);
  // The offset and the speed of sound move each impact's prior, so where a
  // window holds two contacts the chosen one may differ: the impacts timed
  // at the same contact in both runs carry the depth's formula.
  int same = 0;
  for (const MeasuredEvent& p : plain.events)
    for (const MeasuredEvent& k : calibrated.events) {
      if (k.index != p.index || std::abs(*k.t_video_s - *p.t_video_s) > 1e-9) continue;
      ++same;
      const double delay = *p.depth_m / plain.speed_of_sound_mps;
      EXPECT_NEAR(*k.depth_m, v * (delay - 0.004), 1e-6);
      EXPECT_GE(k.uncertainty_m, v * 0.001 - 1e-9);
    }
  EXPECT_GE(same, 1);
  c.temperature_c = 0;
  EXPECT_EQ(measure(c, true).temperature_source, "--temperature-c");
}

TEST_F(MeasureTest, JsonAndCsvHoldOneRecordPerEvent) {
  testing::TempDir tmp;
  MeasureConfig c;
  c.clip = clips().front().first;
  const Measurement m = measure(c, false);
  write_measurement_json(tmp / "m.json", m);
  write_measurement_csv(tmp / "m.csv", m);
  std::ifstream in(tmp / "m.json");
  const nlohmann::json j = nlohmann::json::parse(in);
  EXPECT_EQ(j.at("clip").get<std::string>(), c.clip.string());
  EXPECT_DOUBLE_EQ(j.at("temperature_c").get<double>(), 20.0);
  ASSERT_EQ(j.at("events").size(), m.events.size());
  for (size_t i = 0; i < m.events.size(); ++i) {
    const auto& e = j.at("events")[i];
    EXPECT_DOUBLE_EQ(e.at("depth_m").get<double>(), *m.events[i].depth_m);
    EXPECT_EQ(e.at("box").size(), 4u);
    for (const char* key :
         {"index", "fps", "t_video_s", "t_audio_s", "uncertainty_m", "method", "quality"})
      EXPECT_TRUE(e.contains(key)) << key;
  }
  std::ifstream csv(tmp / "m.csv");
  const std::string text((std::istreambuf_iterator<char>(csv)), {});
  EXPECT_EQ(static_cast<size_t>(std::count(text.begin(), text.end(), '\n')), m.events.size() + 1);
  EXPECT_NE(measurement_table(m).find("physics"), std::string::npos);
}

// A TorchScript "monocular network" whose relative depth grows down the
// image, 1 at the top row to 2 at the bottom: anchoring must scale it so
// that the depth at each impact's object is the measured one.
fs::path script_ramp_network(const fs::path& dir) {
  write_text_file_atomic(dir / "ramp.py",
                         "import sys, torch\n"
                         "class M(torch.nn.Module):\n"
                         "    def forward(self, x):\n"
                         "        h, w = x.shape[2], x.shape[3]\n"
                         "        ramp = 1.0 + torch.arange(h, dtype=torch.float32) / h\n"
                         "        return ramp.view(1, 1, h, 1).expand(1, 1, h, w)\n"
                         "torch.jit.script(M()).save(sys.argv[1])\n");
  const fs::path out = dir / "ramp.pt";
  EXPECT_EQ(
      std::system(("/usr/bin/python3 " + (dir / "ramp.py").string() + " " + out.string()).c_str()),
      0)
      << "/usr/bin/python3 cannot script a module: run scripts/install-deps.sh";
  return out;
}

TEST_F(MeasureTest, SceneDepthIsAnchoredOnTheImpactsDepths) {
  testing::TempDir tmp;
  MeasureConfig c;
  c.clip = clips().front().first;
  c.scene_depth = tmp / "scene.png";
  c.scene_model = script_ramp_network(tmp.path());
  c.scene_output = "relative";
  c.scene_frame_width = 320;
  c.scene_multiple_of = 1;
  const Measurement m = measure(c, false);
  ASSERT_FALSE(m.events.empty());
  ASSERT_TRUE(m.scene);
  const SceneDepth& s = *m.scene;
  ASSERT_TRUE(s.ok()) << s.reason;
  ASSERT_EQ(s.depth_m.cols, 320);
  const io::MediaInfo info = io::probe_media(c.clip);
  EXPECT_EQ(s.depth_m.rows, std::lround(320.0 * info.video->height / info.video->width));
  // The first anchored impact: the map's depth at its box equals its
  // measured range brought onto the optical axis.
  const MeasuredEvent* e = nullptr;
  for (const MeasuredEvent& x : m.events)
    if (x.index == s.impacts.front() && x.method == "physics" && (!e || x.fps > e->fps)) e = &x;
  ASSERT_TRUE(e);
  const io::CameraIntrinsics k =
      io::default_intrinsics(info.video->width, info.video->height, 67.0);
  const double u = e->box[0] + 0.5 * e->box[2], v = e->box[1] + 0.5 * e->box[3];
  const double a = (u - k.cx_px) / k.fx_px, b = (v - k.cy_px) / k.fy_px;
  const double z = *e->depth_m / std::sqrt(1 + a * a + b * b);
  const double scale = 320.0 / info.video->width;
  const int row = static_cast<int>(v * scale), col = static_cast<int>(u * scale);
  EXPECT_NEAR(s.depth_m.at<float>(row, col), z, 0.03 * z);
  // The network's shape is kept: the bottom row twice as far as the top.
  EXPECT_NEAR(s.depth_m.at<float>(s.depth_m.rows - 1, 0) / s.depth_m.at<float>(0, 0),
              2.0 - 1.0 / s.depth_m.rows, 1e-3);
  // JSON says how it was made; the PNG holds depth × 256.
  write_measurement_json(tmp / "m.json", m);
  std::ifstream in(tmp / "m.json");
  const nlohmann::json j = nlohmann::json::parse(in).at("scene_depth");
  EXPECT_EQ(j.at("output").get<std::string>(), "relative");
  EXPECT_GE(j.at("anchors_used").get<int>(), 1);
  EXPECT_EQ(j.at("file").get<std::string>(), c.scene_depth.string());
  EXPECT_NE(measurement_table(m).find("scene depth"), std::string::npos);
  write_depth_map(c.scene_depth, s.depth_m);
  const cv::Mat png = cv::imread(c.scene_depth.string(), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(png.type(), CV_16UC1);
  EXPECT_NEAR(png.at<uint16_t>(row, col) / 256.0, s.depth_m.at<float>(row, col), 1.0 / 256);
}

TEST_F(MeasureTest, SceneDepthRefusesBadOptionsBeforeAnyWork) {
  testing::TempDir tmp;
  MeasureConfig c;
  c.clip = tmp / "never-opened.mov";  // the options are refused before the clip is read
  c.scene_depth = tmp / "scene.jpg";
  c.scene_model = tmp / "none.pt";
  EXPECT_NE(message_of([&] { measure(c, false); }).find("scene.jpg"), std::string::npos);
  c.scene_depth = tmp / "scene.png";
  EXPECT_NE(message_of([&] { measure(c, false); }).find("none.pt: no such model file"),
            std::string::npos);
  c.scene_model.clear();
  EXPECT_NE(message_of([&] { measure(c, false); }).find("needs a monocular network"),
            std::string::npos);
  c.scene_anchor = "learned";
  EXPECT_NE(message_of([&] { measure(c, false); }).find("--scene-anchor"), std::string::npos);
  c.scene_anchor = "physics";
  c.scene_region = "above";
  c.scene_model = tmp / "none.pt";
  EXPECT_NE(message_of([&] { measure(c, false); }).find("anchor_region"), std::string::npos);
  write_text_file_atomic(tmp / "not-a-model.pt", "hello");
  c.scene_region = "object";
  c.scene_model = tmp / "not-a-model.pt";
  EXPECT_NE(message_of([&] { measure(c, false); }).find("not-a-model.pt"), std::string::npos);
  EXPECT_FALSE(fs::exists(c.scene_depth));
}

TEST(DepthMapFile, PngHoldsDepthTimes256AndTiffFloatMetres) {
  testing::TempDir tmp;
  cv::Mat d(2, 3, CV_32FC1, cv::Scalar(0));
  d.at<float>(0, 1) = 1.5f;
  d.at<float>(0, 2) = 12.3456f;
  d.at<float>(1, 0) = 300.0f;  // beyond 16 bits at 1/256 m: saturates
  d.at<float>(1, 1) = -2.0f;   // no depth
  write_depth_map(tmp / "d.png", d);
  const cv::Mat png = cv::imread((tmp / "d.png").string(), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(png.type(), CV_16UC1);
  EXPECT_EQ(png.at<uint16_t>(0, 0), 0);
  EXPECT_EQ(png.at<uint16_t>(0, 1), 384);
  EXPECT_EQ(png.at<uint16_t>(0, 2), std::lround(12.3456 * 256));
  EXPECT_EQ(png.at<uint16_t>(1, 0), 65535);
  EXPECT_EQ(png.at<uint16_t>(1, 1), 0);
  write_depth_map(tmp / "d.tiff", d);
  const cv::Mat tif = cv::imread((tmp / "d.tiff").string(), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(tif.type(), CV_32FC1);
  EXPECT_FLOAT_EQ(tif.at<float>(0, 2), 12.3456f);
  EXPECT_NE(message_of([&] { write_depth_map(tmp / "d.exr", d); }).find("d.exr"),
            std::string::npos);
  write_depth_map(tmp / "new-folder" / "d.png", d);  // a missing folder is made
  EXPECT_TRUE(fs::exists(tmp / "new-folder" / "d.png"));
  EXPECT_NE(
      message_of([&] { write_depth_map(tmp / "d.png" / "d.png", d); }).find("cannot be written"),
      std::string::npos);
  for (const auto& f : fs::recursive_directory_iterator(tmp.path()))
    EXPECT_EQ(f.path().filename().string().rfind(".tmp.", 0), std::string::npos) << f.path();
}

TEST_F(MeasureTest, AWindowWithoutImpactsGivesNoEventsAndSaysWhy) {
  MeasureConfig c;
  c.clip = clips().front().first;
  c.window = "0:0.001";  // in the clip, before any sound
  c.event = "impact";    // auto would go on to look for flashes, and say so last
  const Measurement m = measure(c, false);
  EXPECT_TRUE(m.events.empty());
  EXPECT_EQ(m.impacts, 0);
  ASSERT_FALSE(m.notes.empty());
  EXPECT_NE(m.notes.back().find("no impact"), std::string::npos);
  c.window = "5";
  EXPECT_NE(message_of([&] { measure(c, false); }).find("--window"), std::string::npos);
}

// Settings the clip cannot satisfy are refused, naming the clip, before its
// audio is decoded (issue 16: out-of-range configuration).
TEST_F(MeasureTest, AWindowOutsideTheClipOrARateItDoesNotHaveIsRefused) {
  const fs::path clip = clips().front().first;
  const double fps = io::MediaReader(clip).info().video->nominal_frame_rate.to_double();
  auto refused = [&](const std::function<void(MeasureConfig&)>& edit, const std::string& why) {
    MeasureConfig c;
    c.clip = clip;
    edit(c);
    const std::string m = message_of([&] { measure(c, false); });
    EXPECT_NE(m.find(why), std::string::npos) << why << " -> " << m;
    return m;
  };
  const std::string after =
      refused([](MeasureConfig& c) { c.window = "100:101"; }, "outside the clip");
  EXPECT_NE(after.find(clip.string()), std::string::npos) << after;
  refused([](MeasureConfig& c) { c.window = "-3:-1"; }, "outside the clip");
  refused([&](MeasureConfig& c) { c.fps = {static_cast<int>(2 * fps)}; }, "no faster rate");
  refused([](MeasureConfig& c) { c.fps = {30, 0}; }, "rates must be positive");
  refused([](MeasureConfig& c) { c.fps = {-30}; }, "rates must be positive");
  refused([](MeasureConfig& c) { c.max_impacts = 0; }, "--max-impacts");
  refused([](MeasureConfig& c) { c.max_distance_m = -1; }, "--max-distance-m");
  refused([](MeasureConfig& c) { c.event = "bolt"; }, "--event");
  refused([](MeasureConfig& c) { c.temperature_c = 500; }, "--temperature-c");
  refused([](MeasureConfig& c) { c.pair_threshold = 2; }, "--pair-threshold");
  // The clip's own rate and lower ones, and a window that overlaps it, run.
  MeasureConfig c;
  c.clip = clip;
  c.event = "impact";
  c.window = "-1:100";
  c.fps = {static_cast<int>(std::lround(fps)), static_cast<int>(std::lround(fps / 2))};
  EXPECT_NO_THROW(measure(c, false));
}

// Several bodies colliding in one clip: every impact heard is its own event
// (not one window per collision as the builder groups them), a contact
// explains one sound only, and the impacts that get a depth get their own.
TEST_F(MeasureTest, AMultiCollisionClipGivesOneRowPerImpact) {
  sim::SimulationConfig s = sim::simulation_profile("tiny");
  s.out = *root_ / "multi";
  s.clips = 6;
  s.seed = 3;
  s.distance_max_m = 15.0;
  s.human_motion_share = 0;
  s.multi_collision_share = 1;
  s.lidar = false;
  ASSERT_TRUE(sim::simulate_dataset(s).failed.empty());
  const io::Manifest manifest = io::read_manifest(s.out / "manifest.csv");
  int clips_with_two = 0, several_impacts = 0;
  for (const auto& entry : manifest.entries) {
    MeasureConfig c;
    c.clip = manifest.resolve(entry.video);
    c.rig = s.out / "rig.toml";
    c.event = "impact";
    const Measurement m = measure(c, false);
    const io::ClipTruth truth = io::read_truth(s.out / "truth" / (entry.clip_id + ".json"));
    several_impacts += m.impacts >= 2;
    std::set<int> indices;
    for (size_t i = 0; i < m.events.size(); ++i) {
      const MeasuredEvent& e = m.events[i];
      EXPECT_TRUE(indices.insert(e.index).second)
          << entry.clip_id << ": two rows for impact " << e.index;
      EXPECT_LT(e.index, m.impacts);
      for (size_t j = 0; j < i; ++j)
        EXPECT_GT(std::abs(*m.events[j].t_video_s - *e.t_video_s), 0.5 / e.fps)
            << entry.clip_id << ": one contact for two sounds";
    }
    int near_truth = 0;
    for (const MeasuredEvent& e : m.events) {
      const io::TruthEvent* heard = heard_nearest(truth, *e.t_audio_s);
      near_truth += heard && std::abs(*e.depth_m - heard->distance_m) < 2.5;
    }
    clips_with_two += near_truth >= 2;
  }
  std::printf("clips with several impacts: %d of %zu\n", several_impacts, manifest.entries.size());
  EXPECT_GE(several_impacts, 3) << "impacts of one collision were merged";
  EXPECT_GE(clips_with_two, 1) << "no clip measured two of its impacts";
}

TEST_F(MeasureTest, BadInputIsRefusedWithTheFilesName) {
  testing::TempDir tmp;
  auto refused = [&](const fs::path& clip, const std::string& why) {
    MeasureConfig c;
    c.clip = clip;
    const std::string m = message_of([&] { measure(c, false); });
    EXPECT_NE(m.find(clip.string()), std::string::npos) << m;
    EXPECT_NE(m.find(why), std::string::npos) << m;
  };
  // Video without audio, audio without video, an empty file, a folder.
  {
    io::MediaWriterConfig w;
    w.width = 64, w.height = 48, w.audio_codec = io::AudioCodec::kNone;
    io::MediaWriter writer(tmp / "silent.mp4", w);
    for (int k = 0; k < 24; ++k) writer.write_frame(cv::Mat(48, 64, CV_8UC3, cv::Scalar(k * 4)));
    writer.finish();
  }
  refused(tmp / "silent.mp4", "no audio stream");
  io::AudioBuffer sound;
  sound.sample_rate_hz = 48000;
  sound.channels = 1;
  sound.samples.assign(48000, 0.f);
  io::write_wav(tmp / "sound.wav", sound);
  refused(tmp / "sound.wav", "no video stream");
  std::ofstream(tmp / "empty.mov").close();
  refused(tmp / "empty.mov", "");
  refused(tmp.path(), "folder");
  MeasureConfig c;
  c.clip = clips().front().first;
  c.method = "sonar";
  EXPECT_NE(message_of([&] { measure(c, false); }).find("sonar"), std::string::npos);
  c.method = "learned";
  EXPECT_NE(message_of([&] { measure(c, false); }).find("--models"), std::string::npos);
}

}  // namespace
}  // namespace fbd::infer

namespace fbd::infer {
namespace {

// configs/fbd-measure.toml documents every option at its default.
TEST(MeasureConfigFile, ListsEveryKeyWithItsHelp) {
  fbd::testing::expect_config_file_lists_every_key(
      "fbd-measure.toml", MeasureConfig{}, [](auto v) { visit_measure_fields(v); }, 10);
}

}  // namespace
}  // namespace fbd::infer

namespace fbd::infer {
namespace {

// Two simulated days that differ only in the device's offset: calibration
// at the true distances recovers the difference (the onset detector's own
// lag is common to both and cancels), and measuring with the calibrated rig
// gives the calibration clip's distance back.
TEST(Calibrate, RecoversAKnownOffset) {
  log::set_level(log::Level::kError);
  fbd::testing::TempDir tmp;
  std::map<double, Calibration> by_offset;
  for (double offset_ms : {1.0, 11.0}) {
    sim::SimulationConfig s = sim::simulation_profile("tiny");
    s.out = tmp / ("day" + std::to_string(static_cast<int>(offset_ms)));
    s.clips = 4;
    s.distance_max_m = 12.0;
    s.human_motion_share = 0;
    s.multi_collision_share = 0;
    s.av_offset_mean_ms = offset_ms;
    s.av_offset_std_ms = 0;
    ASSERT_TRUE(sim::simulate_dataset(s).failed.empty());
    const io::Manifest manifest = io::read_manifest(s.out / "manifest.csv");
    std::vector<std::pair<fs::path, double>> clips;
    for (const auto& e : manifest.entries) {
      const io::ClipTruth truth = io::read_truth(s.out / "truth" / (e.clip_id + ".json"));
      clips.emplace_back(manifest.resolve(e.video), truth.distance_m);
    }
    MeasureConfig base;
    base.rig = tmp / ("rig" + std::to_string(static_cast<int>(offset_ms)) + ".toml");
    const Calibration c = calibrate_offset(clips, base, false);
    ASSERT_GE(c.offsets_s.size(), 3u);
    write_calibration(base.rig, c);
    const io::Rig rig = io::read_rig(base.rig);
    EXPECT_TRUE(rig.has_av_offset);
    EXPECT_NEAR(rig.av_offset_s, c.av_offset_s, 1e-9);
    by_offset[offset_ms] = c;

    // Measuring the calibration clips with the rig gives most of their
    // distances back (the offset is a median: one odd clip stays odd). An
    // impact heard in one octave band alone was left out of the calibration
    // (its arrival lags by its band's rise) and is left out here too.
    std::vector<double> errors;
    for (const auto& [clip, distance_m] : clips) {
      MeasureConfig m;
      m.clip = clip;
      m.rig = base.rig;
      const Measurement got = measure(m, false);
      EXPECT_EQ(got.offset_source, "rig");
      for (const MeasuredEvent& e : got.events)
        if (!e.audio_in_one_band) {
          errors.push_back(std::abs(*e.depth_m - distance_m));
          break;
        }
    }
    ASSERT_GE(errors.size(), 3u);
    std::sort(errors.begin(), errors.end());
    EXPECT_LT(errors[errors.size() / 2], 0.3);
  }
  EXPECT_NEAR(by_offset[11.0].av_offset_s - by_offset[1.0].av_offset_s, 0.010, 0.0015);
  EXPECT_THROW(calibrate_offset({{tmp / "none.mov", -1.0}}, MeasureConfig{}, false), Error);
}

}  // namespace
}  // namespace fbd::infer
