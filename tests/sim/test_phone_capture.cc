// What phones record besides a telescope on a tripod at 240 fps: mixed capture
// rates, auto exposure, no zoom and global shutters.
// Each option changes what it should and nothing else.
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include <cmath>
#include <map>
#include <set>
#include <sstream>

#include "../support/temp_dir.h"
#include "fbd/core/atomic_file.h"
#include "fbd/core/error.h"
#include "fbd/core/log.h"
#include "fbd/io/h5_store.h"
#include "fbd/io/manifest.h"
#include "fbd/io/media_reader.h"
#include "fbd/io/rig.h"
#include "fbd/io/truth.h"
#include "fbd/sim/dataset_writer.h"
#include "fbd/sim/scenario.h"

namespace fbd::sim {
namespace {

namespace fs = std::filesystem;
using fbd::testing::TempDir;

const std::vector<double> kRates = {240, 120, 60, 30, 15};

SimulationConfig tiny(int clips = 4) {
  SimulationConfig c = simulation_profile("tiny");
  c.clips = clips;
  return c;
}

double object_size_m(const ClipPlan& p) {
  const BodyPlan& b = p.bodies.at(0);
  return b.motion == MotionKind::kFreeFall ? find_object(b.object).size_m.maxCoeff()
                                           : find_human_motion(b.object).striker.size_m.maxCoeff();
}

const Contact& first_contact(const Trajectory& t) {
  for (const Contact& k : t.contacts())
    if (k.body == 0) return k;
  throw std::runtime_error("no contact of body 0");
}

// ---- Capture draws (plans only: no media) ----

TEST(PhoneCapture, DefaultsKeepTheConfiguredCapture) {
  const SimulationConfig c = tiny();
  for (int i = 0; i < 40; ++i) {
    const ClipPlan p = plan_clip(c, i);
    EXPECT_EQ(p.fps, c.fps);
    EXPECT_EQ(p.readout_s, c.readout_ms * 1e-3);
    EXPECT_EQ(p.exposure_s, c.exposure_ms * 1e-3);
  }
}

TEST(PhoneCapture, FpsMixDrawsEveryRateWithFramesOnBothSidesOfTheContact) {
  SimulationConfig c = tiny();
  c.fps_mix = kRates;
  std::map<double, int> seen;
  const int n = 200;
  for (int i = 0; i < n; ++i) {
    const ClipPlan p = plan_clip(c, i);
    ASSERT_NE(std::find(kRates.begin(), kRates.end(), p.fps), kRates.end()) << p.fps;
    ++seen[p.fps];
    // Each rate's readout fits its frame; a fixed exposure stays what was asked.
    EXPECT_LT(p.readout_s, 1.0 / p.fps);
    EXPECT_EQ(p.exposure_s, c.exposure_ms * 1e-3);
    // Low rates get longer clips: enough frames before and after the first contact.
    const double t = first_contact(build_trajectory(p, c.seed)).t_s;
    EXPECT_GE(std::floor(t * p.fps), c.min_frames_before_contact) << p.clip_id << " " << p.fps;
    EXPECT_GE(std::floor((p.duration_s - t) * p.fps), c.min_frames_before_contact) << p.clip_id;
  }
  ASSERT_EQ(seen.size(), kRates.size());
  for (const auto& [rate, count] : seen) EXPECT_NEAR(count, n / 5.0, n * 0.08) << rate << " fps";
}

TEST(PhoneCapture, AutoExposureFollowsTheRateUpToHalfAFrame) {
  SimulationConfig c = tiny();
  c.fps_mix = kRates;
  c.auto_exposure = true;
  std::map<double, double> longest;
  for (int i = 0; i < 300; ++i) {
    const ClipPlan p = plan_clip(c, i);
    EXPECT_LE(p.exposure_s, 0.5 / p.fps * (1 + 1e-9)) << p.fps;
    EXPECT_GE(p.exposure_s, std::min(c.exposure_ms * 1e-3, 0.5 / p.fps) * (1 - 1e-9));
    longest[p.fps] = std::max(longest[p.fps], p.exposure_s);
  }
  EXPECT_NEAR(longest[240], 1.0 / 500, 1e-12);  // slow motion stays near 2 ms
  EXPECT_NEAR(longest[30], 1.0 / 60, 1e-12);    // half the frame period
  EXPECT_NEAR(longest[15], 1.0 / 30, 1e-12);
  // Indoors (dimmer) the longest two steps; outdoors any from exposure-ms up.
  EXPECT_NEAR(auto_exposure_s(0.002, 30, true, 0.0), 1.0 / 120, 1e-12);
  EXPECT_NEAR(auto_exposure_s(0.002, 30, true, 0.99), 1.0 / 60, 1e-12);
  EXPECT_NEAR(auto_exposure_s(0.002, 30, false, 0.0), 1.0 / 500, 1e-12);
  EXPECT_NEAR(auto_exposure_s(0.003, 240, false, 0.5), 0.5 / 240, 1e-12);  // no step fits
}

TEST(PhoneCapture, SharesPickTheirClipsAndLeaveTheOtherDrawsAlone) {
  const SimulationConfig base = tiny();
  SimulationConfig c = base;
  c.no_zoom_share = 0.5;
  c.global_shutter_share = 0.5;
  const int n = 300;
  int no_zoom = 0, zoomed = 0, global = 0;
  for (int i = 0; i < n; ++i) {
    const ClipPlan a = plan_clip(base, i), b = plan_clip(c, i);
    // What collides, where and how it sounds do not depend on the capture.
    EXPECT_EQ(to_string(a.environment), to_string(b.environment));
    EXPECT_EQ(object_label(a), object_label(b));
    EXPECT_EQ(a.bodies.size(), b.bodies.size());
    EXPECT_EQ(a.temperature_c, b.temperature_c);
    EXPECT_EQ(a.snr_db, b.snr_db);
    EXPECT_EQ(a.av_offset_s, b.av_offset_s);
    if (b.zoom == 1.0 && a.zoom > 1.0) ++no_zoom;
    if (a.zoom > 1.0) ++zoomed;
    // Only a clip without zoom may be drawn nearer; the others keep their zoom
    // and distance.
    if (b.zoom > 1.0) {
      EXPECT_EQ(b.zoom, a.zoom);
      EXPECT_EQ(b.target_distance_m, a.target_distance_m);
    }
    EXPECT_LE(b.target_distance_m, a.target_distance_m * (1 + 1e-12));
    EXPECT_TRUE(b.readout_s == 0.0 || b.readout_s == base.readout_ms * 1e-3);
    global += b.readout_s == 0.0;
  }
  ASSERT_GT(zoomed, 100);
  EXPECT_NEAR(no_zoom / static_cast<double>(zoomed), 0.5, 0.1);
  EXPECT_NEAR(global / static_cast<double>(n), 0.5, 0.08);
}

TEST(PhoneCapture, ClipsWithoutZoomShowSmallButVisibleObjects) {
  SimulationConfig c = tiny();
  c.no_zoom_share = 1.0;
  const double focal_px = 0.5 * c.width / std::tan(0.5 * c.hfov_deg * M_PI / 180.0);
  double smallest = 1e9, largest = 0;
  for (int i = 0; i < 100; ++i) {
    const ClipPlan p = plan_clip(c, i);
    EXPECT_EQ(p.zoom, 1.0);
    EXPECT_GE(p.target_distance_m, c.distance_min_m * (1 - 1e-9));
    EXPECT_LE(p.target_distance_m, c.distance_max_m * (1 + 1e-9));
    const double z = first_contact(build_trajectory(p, c.seed)).position_m.z();
    const double px = focal_px * object_size_m(p) / z;
    EXPECT_GE(px, 0.8 * c.no_zoom_min_object_px) << p.clip_id << " " << p.bodies[0].object;
    smallest = std::min(smallest, px);
    largest = std::max(largest, px);
  }
  EXPECT_LT(smallest, 6.0);  // a few pixels ...
  EXPECT_GT(largest, 20.0);  // ... to tens of pixels
}

TEST(PhoneCapture, BadCaptureSettingsAreRefused) {
  TempDir dir;
  auto refused = [&](const std::function<void(SimulationConfig&)>& edit, const std::string& part) {
    SimulationConfig c = tiny();
    c.out = dir / "out";
    edit(c);
    try {
      validate(c);
      ADD_FAILURE() << "accepted: " << part;
    } catch (const Error& e) {
      EXPECT_EQ(e.kind(), ErrorKind::kInput);
      EXPECT_NE(std::string(e.what()).find(part), std::string::npos) << e.what();
    }
  };
  refused([](SimulationConfig& c) { c.fps_mix = {240, -30}; }, "fps-mix");
  refused([](SimulationConfig& c) { c.fps_mix = {480}; }, "readout-ms");  // 4 ms > 2.08 ms
  refused([](SimulationConfig& c) { c.no_zoom_share = -0.1; }, "no-zoom-share");
  refused([](SimulationConfig& c) { c.global_shutter_share = 2; }, "global-shutter-share");
  SimulationConfig ok = tiny();
  ok.out = dir / "out";
  ok.fps_mix = kRates;
  ok.readout_ms = 4.0;
  EXPECT_NO_THROW(validate(ok));
}

// ---- End to end ----

TEST(PhoneCapture, DatasetDescribesEveryClipsOwnCapture) {
  log::set_level(log::Level::kWarn);
  TempDir dir;
  SimulationConfig c = tiny(3);
  c.out = dir.path();
  c.lidar = false;
  c.fps_mix = {60, 30};
  c.auto_exposure = true;
  c.no_zoom_share = c.global_shutter_share = 1.0;
  const SimulationSummary s = simulate_dataset(c);
  ASSERT_TRUE(s.failed.empty()) << s.failed.front();
  const io::Manifest m = io::read_manifest(dir / "manifest.csv");
  const io::Rig rig = io::read_rig(dir / "rig.toml");
  ASSERT_EQ(m.entries.size(), 3u);
  for (const auto& e : m.entries) {
    SCOPED_TRACE(e.clip_id);
    const io::ClipTruth t = io::read_truth(dir.path() / "truth" / (e.clip_id + ".json"));
    EXPECT_TRUE(t.fps == 60 || t.fps == 30) << t.fps;
    EXPECT_EQ(t.readout_s, 0.0);
    EXPECT_EQ(t.zoom, 1.0);
    EXPECT_LE(t.exposure_s, 0.5 / t.fps + 1e-12);
    // The rig's camera for the clip says the same.
    const io::CameraIntrinsics& k = rig.camera_for(e.clip_id);
    EXPECT_EQ(k.rolling_shutter_readout_s, 0.0);
    EXPECT_NEAR(k.exposure_s, t.exposure_s, 1e-9);
    EXPECT_EQ(k.zoom, 1.0);
    // The video runs at the clip's rate.
    const auto times = io::MediaReader(m.resolve(e.video)).frame_times_s();
    ASSERT_EQ(times.size(), t.frames.size());
    ASSERT_GT(times.size(), 2u * c.min_frames_before_contact);
    EXPECT_NEAR(times[1] - times[0], 1.0 / t.fps, 1e-4);
    // The truth boxes are the masks' boxes.
    const io::H5Store store = io::H5Store::open_read(dir.path() / "truth" / t.mask_file);
    const std::vector<uint8_t> labels = store.read<uint8_t>("/mask");
    ASSERT_EQ(labels.size(), t.frames.size() * c.width * c.height);
    int visible = 0;
    for (size_t f = 0; f < t.frames.size(); ++f) {
      const cv::Mat mask(c.height, c.width, CV_8UC1,
                         const_cast<uint8_t*>(labels.data() + f * c.width * c.height));
      const cv::Rect box = cv::boundingRect(mask);
      EXPECT_EQ(t.frames[f].visible, box.area() > 0);
      if (!t.frames[f].visible) continue;
      ++visible;
      EXPECT_EQ(t.frames[f].bbox, (std::array<int, 4>{box.x, box.y, box.width, box.height}));
    }
    EXPECT_GT(visible, 0);
  }
}

TEST(PhoneCapture, RerunOfAnOlderDatasetWithoutTheNewKeysIsAccepted) {
  log::set_level(log::Level::kWarn);
  TempDir dir;
  SimulationConfig c = tiny(1);
  c.out = dir.path();
  c.lidar = false;
  ASSERT_EQ(simulate_dataset(c).generated, 1);
  // A simulate.toml written before these options existed.
  const fs::path settings = dir / "simulate.toml";
  std::string text = read_text_file(settings), older;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) {
    bool added = false;
    for (const char* key : {"fps-mix", "min-frames-before-contact", "auto-exposure", "no-zoom-",
                            "global-shutter", "shake-", "clutter-"})
      added |= line.rfind(key, 0) == 0;
    if (!added) older += line + "\n";
  }
  ASSERT_LT(older.size(), text.size());
  write_text_file_atomic(settings, older);
  const SimulationSummary again = simulate_dataset(c);
  EXPECT_EQ(again.skipped, 1);
  EXPECT_EQ(again.generated, 0);
  // Turning one of them on is other settings.
  write_text_file_atomic(settings, older);
  c.global_shutter_share = 0.5;
  EXPECT_THROW(simulate_dataset(c), Error);
}

}  // namespace
}  // namespace fbd::sim
