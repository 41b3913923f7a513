// End to end: fbd-simulate's dataset, read back with the project's readers
// and with FFmpeg's command-line tools, checked against the physics.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <set>

#include "../support/temp_dir.h"
#include "fbd/core/atomic_file.h"
#include "fbd/core/error.h"
#include "fbd/core/log.h"
#include "fbd/io/h5_store.h"
#include "fbd/io/lvx.h"
#include "fbd/io/manifest.h"
#include "fbd/io/media_reader.h"
#include "fbd/io/rig.h"
#include "fbd/io/truth.h"
#include "fbd/sim/camera_model.h"
#include "fbd/sim/dataset_writer.h"
#include "fbd/sim/propagation.h"
#include "fbd/sim/scenario.h"

namespace fbd::sim {
namespace {

namespace fs = std::filesystem;
using fbd::testing::TempDir;

SimulationConfig tiny(const fs::path& out, int clips = 4) {
  SimulationConfig c = simulation_profile("tiny");
  c.out = out;
  c.clips = clips;
  return c;
}

TEST(Simulate, TinyDatasetReadsBackWithOurReadersAndFfprobe) {
  log::set_level(log::Level::kWarn);
  TempDir dir;
  SimulationConfig c = tiny(dir.path(), 4);
  const SimulationSummary s = simulate_dataset(c);
  EXPECT_EQ(s.generated, 4);
  EXPECT_TRUE(s.failed.empty());
  const io::Manifest m = io::read_manifest(dir / "manifest.csv");
  ASSERT_EQ(m.entries.size(), 4u);
  const io::Rig rig = io::read_rig(dir / "rig.toml");
  double max_pitch_deg = 0;
  for (const auto& e : m.entries) {
    SCOPED_TRACE(e.clip_id);
    const io::ClipTruth t = io::read_truth(dir.path() / "truth" / (e.clip_id + ".json"));
    EXPECT_EQ(t.entry.clip_id, e.clip_id);
    ASSERT_TRUE(e.distance_m);
    EXPECT_NEAR(*e.distance_m, t.distance_m, 1e-4);
    EXPECT_GE(t.distance_m, c.distance_min_m * 0.8);
    EXPECT_LE(t.distance_m, c.distance_max_m * 1.2);
    // Video: our reader and ffprobe agree it is H.264 + AAC at the right size and rate.
    io::MediaReader reader(m.resolve(e.video));
    ASSERT_TRUE(reader.info().video && reader.info().audio);
    EXPECT_EQ(reader.info().video->width, c.width);
    EXPECT_EQ(reader.info().audio->sample_rate_hz, 48000);
    const auto times = reader.frame_times_s();
    ASSERT_EQ(times.size(), t.frames.size());
    for (size_t i = 0; i < times.size(); ++i) ASSERT_NEAR(times[i], t.frames[i].t_s, 2e-5);
    if (fbd::testing::have_program("ffprobe")) {
      const std::string probe = (dir / "probe.txt").string();
      ASSERT_EQ(std::system(("ffprobe -v error -show_entries stream=codec_name -of csv=p=0 " +
                             m.resolve(e.video).string() + " > " + probe)
                                .c_str()),
                0);
      const std::string codecs = read_text_file(probe);
      EXPECT_NE(codecs.find("h264"), std::string::npos);
      EXPECT_NE(codecs.find("aac"), std::string::npos);
    }
    // LiDAR: ~100 000 points/s of a Mid-70.
    const io::LidarRecording scan = io::read_lvx(m.resolve(e.lidar));
    EXPECT_NEAR(static_cast<double>(scan.point_count()), 100000.0 * c.lidar_duration_s,
                0.03 * 100000.0 * c.lidar_duration_s);
    EXPECT_EQ(scan.devices.at(0).device_type, 6);
    EXPECT_GT(t.anchor_range_m, 0.0);
    EXPECT_NO_THROW(rig.camera_for(e.clip_id));
    // The rig's one lidar→camera transform, undone by the camera's own pitch,
    // puts the scan's ground level: the LiDAR is fixed to the phone and
    // shares its aim. A scan projected as if the camera looked level would
    // see the ground tilted by the pitch, spread over metres in height.
    CameraOptions cam;
    cam.pitch_deg = t.pitch_deg;
    const CameraModel camera(cam);
    std::map<long, int> height_bins;  // 0.1 m bins of the world height
    int seen = 0;
    for (const io::LidarFrame& f : scan.frames) {
      for (const io::LidarPoint& q : f.points) {
        Eigen::Vector3d c;
        for (int i = 0; i < 3; ++i)
          c[i] = rig.lidar_to_camera_rotation[i][0] * q.x_m +
                 rig.lidar_to_camera_rotation[i][1] * q.y_m +
                 rig.lidar_to_camera_rotation[i][2] * q.z_m + rig.lidar_to_camera_translation_m[i];
        const Eigen::Vector3d w = camera.camera_to_world(c);
        if (!(w.z() > 2.0 && w.z() < 40.0)) continue;
        ++seen;
        ++height_bins[std::lround(std::floor(w.y() / 0.1))];
      }
    }
    int mode = 0;
    for (const auto& [bin, n] : height_bins) mode = std::max(mode, n);
    ASSERT_GT(seen, 0);
    EXPECT_GT(static_cast<double>(mode) / seen, 0.25) << "pitch " << t.pitch_deg << " deg";
    max_pitch_deg = std::max(max_pitch_deg, std::abs(t.pitch_deg));
    // Truth arithmetic: arrival = contact + d / v(T) + AV offset.
    const double v = speed_of_sound_mps(t.temperature_c);
    for (const io::TruthEvent& ev : t.events) {
      if (!ev.audible) continue;
      const double d = std::hypot(ev.position_m[0], ev.position_m[1], ev.position_m[2]);
      EXPECT_NEAR(ev.distance_m, d, 1e-9);
      EXPECT_NEAR(ev.t_audio_arrival_s, ev.t_contact_s + d / v + t.av_offset_s, 0.5 / 48000);
    }
  }
  EXPECT_TRUE(fs::exists(dir / "truth" / (m.entries[0].clip_id + "_mask.h5")));
  EXPECT_GT(max_pitch_deg, 2.0);  // else the anchor check above cannot see a misaligned scan
}

TEST(Simulate, TruthMasksLabelEachBody) {
  // Multi-body clips: every body that makes a sound is in the masks under its
  // own label (index + 1), so each contact can be checked on its own body.
  log::set_level(log::Level::kWarn);
  TempDir dir;
  SimulationConfig c = tiny(dir.path(), 2);
  c.multi_collision_share = 1.0;
  c.motions = {"free_fall"};
  c.lidar = false;
  ASSERT_EQ(simulate_dataset(c).generated, 2);
  for (const auto& e : io::read_manifest(dir / "manifest.csv").entries) {
    SCOPED_TRACE(e.clip_id);
    const io::ClipTruth t = io::read_truth(dir.path() / "truth" / (e.clip_id + ".json"));
    const io::H5Store store = io::H5Store::open_read(dir.path() / "truth" / t.mask_file);
    const std::vector<uint8_t> labels = store.read<uint8_t>("/mask");
    const std::set<int> seen(labels.begin(), labels.end());
    std::set<int> bodies;
    for (const io::TruthEvent& ev : t.events) bodies.insert(ev.body);
    EXPECT_GE(bodies.size(), 2u);
    for (int b : bodies) EXPECT_TRUE(seen.count(b + 1)) << "body " << b << " has no mask pixels";
  }
}

TEST(Simulate, ContactTimesComeFromThePhysicsNotTheFrames) {
  SimulationConfig c = tiny("/tmp/unused", 6);
  for (int i = 0; i < c.clips; ++i) {
    const ClipPlan plan = plan_clip(c, i);
    const Trajectory traj = build_trajectory(plan, c.seed);
    ASSERT_FALSE(traj.contacts().empty());
    for (const Contact& k : traj.contacts()) {
      if (k.kind != ContactKind::kBounce) continue;
      EXPECT_LT(std::abs(traj.clearance_m(k.t_s, k.body)), 1e-6) << plan.clip_id;
      EXPECT_GT(traj.clearance_m(k.t_s - 1e-3, k.body), 0.0) << plan.clip_id;
      // Not snapped to the 240 fps frame grid.
      const double frames = k.t_s * c.fps;
      if (&k == &traj.contacts().front()) {
        EXPECT_GT(std::abs(frames - std::round(frames)), 1e-6);
      }
    }
  }
}

TEST(Simulate, FirstContactAndItsSoundFitInsideEveryClip) {
  SimulationConfig c = simulation_profile("tiny");
  c.distance_max_m = 65;
  for (int i = 0; i < 60; ++i) {
    const ClipPlan plan = plan_clip(c, i);
    const Trajectory traj = build_trajectory(plan, c.seed);
    const Contact& first = traj.contacts().front();
    EXPECT_GT(first.t_s, 0.05) << plan.clip_id;
    EXPECT_LT(first.t_s + first.position_m.norm() / 331.0 + 0.05, plan.duration_s) << plan.clip_id;
  }
}

TEST(Simulate, AudioOnsetLandsAtContactPlusFlightTimePlusOffset) {
  log::set_level(log::Level::kWarn);
  TempDir dir;
  SimulationConfig c = tiny(dir.path(), 2);
  // A clean recording of sharp wooden hits: no noise floor, no reflections, lossless audio.
  c.objects = {"wooden_block"};
  c.motions = {"free_fall"};
  c.multi_collision_share = 0;
  c.distractor_sound_share = 0;
  c.snr_db_min = c.snr_db_max = 200;
  c.reverb = c.ground_reflection = c.air_absorption = false;
  c.audio_codec = "pcm";
  c.av_offset_mean_ms = 2.0;
  ASSERT_TRUE(simulate_dataset(c).failed.empty());
  const io::Manifest m = io::read_manifest(dir / "manifest.csv");
  for (const auto& e : m.entries) {
    SCOPED_TRACE(e.clip_id);
    const io::ClipTruth t = io::read_truth(dir.path() / "truth" / (e.clip_id + ".json"));
    const io::AudioTrack audio = io::MediaReader(m.resolve(e.video)).read_audio(48000);
    const io::TruthEvent& first = t.events.front();
    ASSERT_TRUE(first.audible);
    float peak = 0;
    for (float x : audio.samples) peak = std::max(peak, std::abs(x));
    ASSERT_GT(peak, 0.01f);
    const int64_t arrival = audio.sample_at(first.t_audio_arrival_s);
    int64_t onset = -1;
    for (size_t i = 0; i < audio.samples.size(); ++i)
      if (std::abs(audio.samples[i]) > 0.01f * peak) {
        onset = static_cast<int64_t>(i);
        break;
      }
    // Nothing audible before the sound can have arrived, and the sharp wooden
    // onset shows up within half a millisecond after it.
    EXPECT_GE(onset, arrival - 1);
    EXPECT_LE(onset, arrival + 24);
  }
}

TEST(Simulate, SameSeedGivesIdenticalManifestAndTruth) {
  log::set_level(log::Level::kWarn);
  TempDir a, b;
  SimulationConfig ca = tiny(a.path(), 3), cb = tiny(b.path(), 3);
  ca.lidar = cb.lidar = false;
  simulate_dataset(ca);
  simulate_dataset(cb);
  EXPECT_EQ(read_text_file(a / "manifest.csv"), read_text_file(b / "manifest.csv"));
  for (const char* id : {"clip00000", "clip00001", "clip00002"})
    EXPECT_EQ(read_text_file(a.path() / "truth" / (std::string(id) + ".json")),
              read_text_file(b.path() / "truth" / (std::string(id) + ".json")));
  SimulationConfig other = tiny(b.path() / "other", 3);
  other.lidar = false;
  other.seed = 2;
  simulate_dataset(other);
  EXPECT_NE(read_text_file(a / "manifest.csv"),
            read_text_file(b.path() / "other" / "manifest.csv"));
}

TEST(Simulate, RerunSkipsCompleteClipsAndRefusesOtherSettings) {
  log::set_level(log::Level::kWarn);
  TempDir dir;
  SimulationConfig c = tiny(dir.path(), 2);
  c.lidar = false;
  EXPECT_EQ(simulate_dataset(c).generated, 2);
  const auto stamp = fs::last_write_time(dir.path() / "clips" / "clip00000.mov");
  fs::remove(dir.path() / "truth" / "clip00001.json");  // an interrupted clip
  c.clips = 3;
  const SimulationSummary again = simulate_dataset(c);
  EXPECT_EQ(again.skipped, 1);
  EXPECT_EQ(again.generated, 2);
  EXPECT_EQ(fs::last_write_time(dir.path() / "clips" / "clip00000.mov"), stamp);
  EXPECT_EQ(io::read_manifest(dir / "manifest.csv").entries.size(), 3u);
  SimulationConfig changed = c;
  changed.fps = 120;
  EXPECT_THROW(simulate_dataset(changed), Error);
}

TEST(Simulate, RerunCountsASettingMissingFromAnOlderDatasetAsItsDefault) {
  // Options added after a dataset was made are absent from its simulate.toml;
  // at their defaults they leave its clips as they were, so it stays resumable.
  log::set_level(log::Level::kWarn);
  TempDir dir;
  SimulationConfig c = tiny(dir.path(), 1);
  c.lidar = false;
  ASSERT_EQ(simulate_dataset(c).generated, 1);
  const fs::path settings = dir / "simulate.toml";
  const std::string text = read_text_file(settings);
  const size_t at = text.find("\npcd = false\n");
  ASSERT_NE(at, std::string::npos);
  const std::string older = text.substr(0, at + 1) + text.substr(at + 12);
  write_text_file_atomic(settings, older);
  EXPECT_EQ(simulate_dataset(c).skipped, 1);
  EXPECT_NE(read_text_file(settings).find("\npcd = false\n"), std::string::npos);
  // Missing but not at its default: other settings.
  write_text_file_atomic(settings, older);
  c.pcd = true;
  EXPECT_THROW(simulate_dataset(c), Error);
}

TEST(Simulate, BadSettingsFailBeforeAnyWork) {
  TempDir dir;
  auto expect_bad = [&](const std::function<void(SimulationConfig&)>& edit,
                        const std::string& part) {
    SimulationConfig c = tiny(dir.path() / "out");
    edit(c);
    try {
      simulate_dataset(c);
      ADD_FAILURE() << "accepted: " << part;
    } catch (const Error& e) {
      EXPECT_EQ(e.kind(), ErrorKind::kInput);
      EXPECT_NE(std::string(e.what()).find(part), std::string::npos) << e.what();
    }
    EXPECT_FALSE(fs::exists(dir.path() / "out")) << "wrote output for bad settings: " << part;
  };
  expect_bad([](SimulationConfig& c) { c.profile = "huge"; }, "unknown profile");
  expect_bad([](SimulationConfig& c) { c.materials = {"glass"}; }, "unknown material");
  expect_bad([](SimulationConfig& c) { c.motions = {"jumping"}; }, "unknown motion");
  expect_bad([](SimulationConfig& c) { c.distance_min_m = -3; }, "distance must be positive");
  expect_bad([](SimulationConfig& c) { c.fps = 0; }, "fps");
  expect_bad([](SimulationConfig& c) { c.distance_max_m = 80; }, "65 m");
  expect_bad([](SimulationConfig& c) { c.sample_folder = "/nonexistent/samples"; },
             "sample folder");
  std::ofstream(dir.path() / "a_file") << "not a folder";
  expect_bad([&](SimulationConfig& c) { c.out = dir.path() / "a_file" / "out"; }, "cannot create");
  expect_bad([&](SimulationConfig& c) { c.out = dir.path() / "a_file"; }, "not a folder");
  // An existing dataset is untouched by a refused run.
  SimulationConfig good = tiny(dir.path() / "kept", 1);
  good.lidar = false;
  simulate_dataset(good);
  const std::string manifest = read_text_file(dir.path() / "kept" / "manifest.csv");
  good.fps = -1;
  EXPECT_THROW(simulate_dataset(good), Error);
  EXPECT_EQ(read_text_file(dir.path() / "kept" / "manifest.csv"), manifest);
}

TEST(Simulate, ScenarioMixFollowsTheConfig) {
  SimulationConfig c = simulation_profile("quick");
  c.clips = 200;
  std::set<std::string> materials, motions, environments;
  int multi = 0, human = 0;
  for (int i = 0; i < c.clips; ++i) {
    const ClipPlan p = plan_clip(c, i);
    materials.insert(material_label(p));
    motions.insert(motion_label(p));
    environments.insert(to_string(p.environment));
    multi += p.bodies.size() > 1;
    human += p.bodies[0].motion != MotionKind::kFreeFall;
    EXPECT_GE(p.zoom, 1.0);
    EXPECT_GT(p.duration_s, p.target_distance_m / 360.0);
  }
  EXPECT_EQ(environments.size(), 5u);
  EXPECT_GE(materials.size(), 6u);
  EXPECT_EQ(motions.size(), 3u);
  EXPECT_NEAR(multi / 200.0, c.multi_collision_share, 0.08);
  EXPECT_NEAR(human / 200.0, c.human_motion_share, 0.08);
  c.materials = {"metal"};
  c.motions = {"free_fall"};
  for (int i = 0; i < 20; ++i) EXPECT_EQ(material_label(plan_clip(c, i)), "metal");
  // Plans are a pure function of (seed, index).
  EXPECT_EQ(plan_clip(c, 7).target_distance_m, plan_clip(c, 7).target_distance_m);
}

}  // namespace
}  // namespace fbd::sim
