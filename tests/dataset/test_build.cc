// fbd-build-dataset end to end on a simulated recording day, then on the bad
// inputs a real one brings.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <set>

#include "../support/temp_dir.h"
#include "fbd/core/atomic_file.h"
#include "fbd/core/error.h"
#include "fbd/core/log.h"
#include "fbd/dataset/builder.h"
#include "fbd/io/csv.h"
#include "fbd/io/h5_store.h"
#include "fbd/io/lvx.h"
#include "fbd/io/manifest.h"
#include "fbd/io/truth.h"
#include "fbd/sim/dataset_writer.h"
#include "fbd/sim/livox_scan.h"

namespace fbd::dataset {
namespace {

namespace fs = std::filesystem;

// One simulated day shared by the tests of this file.
class BuildTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    log::set_level(log::Level::kWarn);
    root_ = new fs::path(fs::temp_directory_path() / ("fbd_build_" + std::to_string(::getpid())));
    fs::remove_all(*root_);
    sim::SimulationConfig s = sim::simulation_profile("tiny");
    s.out = *root_ / "day";
    s.clips = 6;
    s.lidar_duration_s = 2.0;  // the study merged a few seconds of scan
    s.distance_max_m = 15.0;
    s.human_motion_share = 0;
    s.multi_collision_share = 0;
    ASSERT_TRUE(sim::simulate_dataset(s).failed.empty());
    BuildConfig c = config("store");
    summary_ = new BuildSummary(build_dataset(c));
  }
  static void TearDownTestSuite() {
    if (!std::getenv("FBD_KEEP_TEST_FILES")) fs::remove_all(*root_);
    delete root_;
    delete summary_;
  }
  static BuildConfig config(const std::string& out,
                            const std::string& manifest = "day/manifest.csv") {
    BuildConfig c;
    c.manifest = *root_ / manifest;
    c.rig = *root_ / "day" / "rig.toml";
    c.out = *root_ / out;
    c.keep_parts = true;  // the rerun and merge tests read them
    return c;
  }
  static fs::path* root_;
  static BuildSummary* summary_;
};
fs::path* BuildTest::root_ = nullptr;
BuildSummary* BuildTest::summary_ = nullptr;

TEST_F(BuildTest, StoreHoldsSequencesPairsAndDepthSamplesByTheRules) {
  ASSERT_TRUE(summary_->failed.empty()) << summary_->failed.front();
  io::H5Store s = io::H5Store::open_read(*root_ / "store" / "store.h5");
  EXPECT_EQ(s.attr_string("/", "format"), "fbd-store");
  EXPECT_EQ(s.attr_int("/", "schema_version"), 2);
  const auto ids = s.read_strings("/index/sequences");
  ASSERT_EQ(ids.size(), 6u);
  int pairs_expected = 0;
  std::map<std::string, std::set<std::string>> split_of_clip;
  for (const auto& id : ids) {
    const std::string g = "/sequences/" + id;
    split_of_clip[s.attr_string(g, "clip_id")].insert(s.attr_string(g, "split"));
    const io::ClipTruth t =
        io::read_truth(*root_ / "day" / "truth" / (s.attr_string(g, "clip_id") + ".json"));
    // Distance from the LiDAR anchor within 5 cm of the simulated one.
    EXPECT_EQ(s.attr_string(g, "distance_source"), "lidar");
    EXPECT_NEAR(s.attr_double(g, "distance_m"), t.distance_m, 0.05) << id;
    // Collision labels: the frames around the true sound arrival.
    const auto times = s.read<double>(g + "/t_video_s");
    const auto label = s.read<uint8_t>(g + "/collision_label");
    ASSERT_EQ(times.size(), label.size());
    // Every labelled frame must hold a true arrival (bounces included) and the
    // first arrival must be labelled; detected onsets sit within a few ms of
    // the truth (up to ~5 ms under reverberation), so frames at the edge are not judged.
    auto near_edge = [&](size_t n, double a) {
      return std::abs(times[n - 1] - a) < 0.006 || std::abs(times[n + 1] - a) < 0.006;
    };
    for (size_t n = 1; n + 1 < times.size(); ++n) {
      bool holds = false, edge = false;
      for (const auto& ev : t.events) {
        if (!ev.audible) continue;
        holds |= times[n - 1] <= ev.t_audio_arrival_s && ev.t_audio_arrival_s <= times[n + 1];
        edge |= near_edge(n, ev.t_audio_arrival_s);
      }
      for (const auto& d : t.distractor_sounds) {  // off-screen impacts are impacts too
        holds |= times[n - 1] <= d.t_audio_arrival_s && d.t_audio_arrival_s <= times[n + 1];
        edge |= near_edge(n, d.t_audio_arrival_s);
      }
      if (!edge && label[n]) {
        EXPECT_TRUE(holds) << id << " frame " << n << " labelled without an arrival";
      }
      const double first = t.events.front().t_audio_arrival_s;
      if (!near_edge(n, first) && times[n - 1] <= first && first <= times[n + 1]) {
        EXPECT_EQ(label[n], 1) << id << " frame " << n << " holds the first arrival";
      }
    }
    io::Dims d;
    s.read<uint8_t>(g + "/frames_crop", &d);
    EXPECT_EQ(d, (io::Dims{times.size(), 128, 128, 3}));
    EXPECT_EQ(s.dims(g + "/frame_full").size(), 3u);
    const int64_t full_frame = s.attr_int(g, "frame_full_index");
    EXPECT_TRUE(full_frame >= 0 && static_cast<size_t>(full_frame) < times.size());
    EXPECT_EQ(s.dims(g + "/fps/240").at(0), times.size());
    EXPECT_NEAR(static_cast<double>(s.dims(g + "/fps/30").at(0)), times.size() / 8.0, 1.0);
    EXPECT_TRUE(s.exists(g + "/depth_map"));
    pairs_expected += 40;
  }
  for (const auto& [clip, splits] : split_of_clip)
    EXPECT_EQ(splits.size(), 1u) << clip << " on both sides";
  // 20 valid + 20 invalid pairs per sequence, labels and masks consistent.
  int total = 0, valid = 0;
  for (const char* split : {"train", "test"}) {
    const std::string g = std::string("/pairs/") + split;
    if (!s.exists(g)) continue;
    const auto label = s.read<uint8_t>(g + "/label");
    const auto kind = s.read<int32_t>(g + "/kind");
    const auto mask = s.read<uint8_t>(g + "/mask");
    const auto seq = s.read<int32_t>(g + "/sequence"),
               audio_seq = s.read<int32_t>(g + "/audio_sequence");
    EXPECT_EQ(s.dims(g + "/flow"), (io::Dims{label.size(), 128, 128, 2}));
    EXPECT_DOUBLE_EQ(s.attr_double(g, "flow_scale_px"), 1.0 / 64);
    // A pair's image is its sequence's crop at its frame, stored only there.
    EXPECT_FALSE(s.exists(g + "/rgb"));
    {
      const auto frame = s.read<int32_t>(g + "/frame");
      for (size_t i = 0; i < label.size(); ++i)
        EXPECT_LT(static_cast<uint64_t>(frame[i]),
                  s.dims("/sequences/" + ids[seq[i]] + "/frames_crop").at(0));
    }
    EXPECT_EQ(s.dims(g + "/audio").at(1), 3200u);  // 66.7 ms at 48 kHz
    for (size_t i = 0; i < label.size(); ++i) {
      EXPECT_EQ(label[i] == 1, kind[i] == 0);
      const size_t px = 128 * 128;
      const bool any = std::any_of(mask.begin() + i * px, mask.begin() + (i + 1) * px,
                                   [](uint8_t m) { return m; });
      if (label[i] == 0) {
        EXPECT_FALSE(any);
      }
      if (kind[i] == 2) {
        EXPECT_NE(seq[i], audio_seq[i]);
        EXPECT_NE(s.attr_string("/sequences/" + ids[seq[i]], "object"),
                  s.attr_string("/sequences/" + ids[audio_seq[i]], "object"));
      }
      valid += label[i];
    }
    total += static_cast<int>(label.size());
  }
  EXPECT_EQ(valid, 20 * 6);
  EXPECT_GE(total, pairs_expected - 20);  // other-object pairs need a partner in the split
  EXPECT_LE(total, pairs_expected);
  // Multi-collision pairs: about a quarter as many as single ones, 2–3 collisions each.
  ASSERT_TRUE(s.exists("/multi/train"));
  const auto multi_label = s.read<uint8_t>("/multi/train/label");
  const int train_pairs = static_cast<int>(s.dims("/pairs/train/label").at(0));
  EXPECT_NEAR(static_cast<double>(multi_label.size()), 0.25 * train_pairs, 1.0);
  EXPECT_GT(std::count(multi_label.begin(), multi_label.end(), 1), 0);
  for (int32_t n : s.read<int32_t>("/multi/train/seq_collisions")) EXPECT_TRUE(n == 2 || n == 3);
  // Readable with h5py, as docs/formats.md promises.
  if (fbd::testing::run_quiet("/usr/bin/python3 -c 'import h5py'") == 0) {
    std::ofstream(*root_ / "check.py")
        << "import h5py, sys\n"
           "f = h5py.File(sys.argv[1], 'r')\n"
           "assert f.attrs['schema_version'] == 2\n"
           "ids = [i.decode() if isinstance(i, bytes) else i for i in f['index/sequences'][:]]\n"
           "g = f['sequences/' + ids[0]]\n"
           "assert g['frames_crop'].shape[1:] == (128, 128, 3)\n"
           "assert f['pairs/train/flow'].shape[-1] == 2\n"
           "assert f['depth/train/audio'].shape[0] == f['depth/train/distance_m'].shape[0]\n";
    EXPECT_EQ(fbd::testing::run_quiet("/usr/bin/python3 " + (*root_ / "check.py").string() + " " +
                                      (*root_ / "store" / "store.h5").string()),
              0);
  }
  // Report and events are written beside the store.
  const io::CsvTable rep = io::CsvTable::read(*root_ / "store" / "report.csv");
  EXPECT_EQ(rep.rows(), 6u);
  for (size_t r = 0; r < rep.rows(); ++r) {
    EXPECT_EQ(rep.cell(r, "status"), "ok");
    EXPECT_FALSE(rep.cell(r, "anchor_range_m").empty());
    EXPECT_FALSE(rep.cell(r, "mask_iou").empty());
    EXPECT_FALSE(rep.cell(r, "material").empty());
  }
  // The mask IoU broken down by material, motion and distance.
  const std::string md = read_text_file(*root_ / "store" / "report.md");
  for (const char* table :
       {"| material | clips | mean mask IoU |", "| motion | clips |", "| distance | clips |"})
    EXPECT_NE(md.find(table), std::string::npos) << table;
  const io::CsvTable events = io::CsvTable::read(*root_ / "store" / "events.csv");
  EXPECT_GT(events.rows(), 0u);
  for (size_t r = 0; r < events.rows(); ++r) {
    const std::string track = events.cell(r, "track");
    EXPECT_TRUE(track == "centroid" || track == "flow") << track;
    EXPECT_FALSE(events.cell(r, "fit").empty());
    EXPECT_EQ(events.cell(r, "flow_backend") == "none", track == "centroid");
  }
}

TEST_F(BuildTest, LowRatesFindTheirEventsInAWiderWindow) {
  // ±0.15 s holds 9 frames at 30 fps, too few for the coarse stage; the
  // event search widens to 8 periods a side. Its frames outside the stored
  // sequence are reported as -1, the rest index the stored variant.
  const io::CsvTable events = io::CsvTable::read(*root_ / "store" / "events.csv");
  io::H5Store s = io::H5Store::open_read(*root_ / "store" / "store.h5");
  std::set<std::string> timed_at_30;
  for (size_t r = 0; r < events.rows(); ++r) {
    const std::string clip = events.cell(r, "clip_id"), fps = events.cell(r, "fps");
    const std::string id = events.cell(r, "event") == "0" && s.exists("/sequences/" + clip)
                               ? clip
                               : clip + "_" + events.cell(r, "event");
    ASSERT_TRUE(s.exists("/sequences/" + id)) << id;
    const size_t stored = s.read<int32_t>("/sequences/" + id + "/fps/" + fps).size();
    for (const char* col : {"frame_before", "frame_after"}) {
      const int f = std::stoi(events.cell(r, col));
      EXPECT_TRUE(f == -1 || (f >= 0 && static_cast<size_t>(f) < stored))
          << id << " " << col << " " << f;
    }
    if (fps == "30") {
      timed_at_30.insert(clip);
      const io::ClipTruth t = io::read_truth(*root_ / "day" / "truth" / (clip + ".json"));
      double nearest = 1e9;
      for (const auto& e : t.events)
        nearest =
            std::min(nearest, std::abs(std::stod(events.cell(r, "t_video_s")) - e.t_contact_s));
      EXPECT_LT(nearest, 1.0 / 30) << clip << " at 30 fps";
    }
  }
  EXPECT_GE(timed_at_30.size(), 3u) << "of 6 clips timed at 30 fps";
}

TEST_F(BuildTest, RerunSkipsCompleteClips) {
  const BuildSummary again = build_dataset(config("store"));
  EXPECT_EQ(again.skipped, 6);
  EXPECT_EQ(again.built, 0);
  EXPECT_EQ(
      io::H5Store::open_read(*root_ / "store" / "store.h5").read_strings("/index/sequences").size(),
      6u);
}

TEST_F(BuildTest, PartFilesGoOnceTheStoreIsAssembled) {
  const io::Manifest m = io::read_manifest(*root_ / "day" / "manifest.csv");
  io::write_manifest(*root_ / "day" / "two.csv", {m.entries[0], m.entries[1]});
  BuildConfig c = config("no_parts", "day/two.csv");
  c.keep_parts = false;
  const BuildSummary s = build_dataset(c);
  EXPECT_TRUE(s.failed.empty());
  EXPECT_FALSE(fs::exists(*root_ / "no_parts" / "parts"));
  const io::H5Store store = io::H5Store::open_read(*root_ / "no_parts" / "store.h5");
  EXPECT_EQ(store.read_strings("/index/sequences").size(), 2u);
}

TEST_F(BuildTest, ShardsMergeIntoTheSameStore) {
  for (const char* shard : {"0/2", "1/2"}) {
    BuildConfig c = config("sharded");
    c.shard = shard;
    const BuildSummary s = build_dataset(c);
    EXPECT_EQ(s.clips, 3);
    EXPECT_FALSE(s.assembled);
  }
  EXPECT_FALSE(fs::exists(*root_ / "sharded" / "store.h5"));
  const BuildSummary merged = build_dataset(config("sharded"), /*merge_only=*/true);
  EXPECT_TRUE(merged.failed.empty());
  EXPECT_EQ(
      io::H5Store::open_read(*root_ / "sharded" / "store.h5").read_strings("/index/sequences"),
      io::H5Store::open_read(*root_ / "store" / "store.h5").read_strings("/index/sequences"));
}

// A merge rerun after the store is assembled (its parts removed) used to
// replace it with an empty store; one with no part at all is refused now and
// the store is left as it is. An empty manifest is refused before any output.
TEST_F(BuildTest, AMergeWithNothingToMergeLeavesTheStoreAsItIs) {
  const io::Manifest m = io::read_manifest(*root_ / "day" / "manifest.csv");
  io::write_manifest(*root_ / "day" / "one.csv", {m.entries[0]});
  BuildConfig c = config("merged_once", "day/one.csv");
  c.keep_parts = false;
  ASSERT_TRUE(build_dataset(c).failed.empty());
  ASSERT_FALSE(fs::exists(*root_ / "merged_once" / "parts"));
  const std::string store = read_text_file(*root_ / "merged_once" / "store.h5");
  try {
    build_dataset(c, /*merge_only=*/true);
    ADD_FAILURE() << "a merge without parts was accepted";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kInput);
    EXPECT_NE(std::string(e.what()).find("no complete part file"), std::string::npos) << e.what();
  }
  EXPECT_EQ(read_text_file(*root_ / "merged_once" / "store.h5"), store);

  io::write_manifest(*root_ / "day" / "none.csv", {});
  BuildConfig none = config("from_none", "day/none.csv");
  try {
    build_dataset(none);
    ADD_FAILURE() << "an empty manifest was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("lists no clips"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(*root_ / "from_none"));
}

void corrupt(const fs::path& p, size_t offset, const std::string& bytes) {
  std::fstream f(p, std::ios::in | std::ios::out | std::ios::binary);
  f.seekp(static_cast<std::streamoff>(offset));
  f.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

// A variant above the clips' own rate would be every frame under another
// rate's name; it is refused before anything is written.
TEST_F(BuildTest, FrameRatesAboveTheClipsAreRefusedBeforeAnyWork) {
  BuildConfig c = config("too_fast");
  c.fps_variants = {960, 30};
  try {
    build_dataset(c);
    ADD_FAILURE() << "a 960 fps variant of slower clips was built";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kInput);
    EXPECT_EQ(e.subject(), "fps-variants");
    EXPECT_NE(e.reason().find("960 fps is above the frame rate of 6 clips: clip"),
              std::string::npos)
        << e.reason();
    EXPECT_NE(e.reason().find(" fps)"), std::string::npos) << e.reason();
  }
  EXPECT_FALSE(fs::exists(*root_ / "too_fast"));
}

TEST_F(BuildTest, BadClipsFailOneByOneWithClearReasons) {
  const fs::path day = *root_ / "day";
  const fs::path bad = *root_ / "bad";
  fs::create_directories(bad);
  const io::Manifest m = io::read_manifest(day / "manifest.csv");
  std::vector<io::ManifestEntry> rows = {m.entries[0], m.entries[1]};
  auto add = [&](const std::string& id, const fs::path& video, const fs::path& lidar,
                 const std::string& material = "wood") {
    io::ManifestEntry e = m.entries[2];
    e.clip_id = id;
    e.video = video;
    e.lidar = lidar;
    e.material = material;
    rows.push_back(e);
  };
  const fs::path good_video = day / m.entries[2].video, good_lidar = day / m.entries[2].lidar;
  rows[0].video = day / rows[0].video;
  rows[0].lidar = day / rows[0].lidar;
  rows[1].video = day / rows[1].video;
  rows[1].lidar = day / rows[1].lidar;
  add("missing_video", bad / "nothing.mov", good_lidar);
  add("unknown_material", good_video, good_lidar, "glass");
  fs::copy_file(good_video, bad / "truncated.mov");
  fs::resize_file(bad / "truncated.mov", fs::file_size(good_video) / 3);
  add("truncated_mov", bad / "truncated.mov", good_lidar);
  ASSERT_EQ(std::system(("ffmpeg -nostdin -v error -y -i " + good_video.string() + " -an -c copy " +
                         (bad / "silent.mov").string())
                            .c_str()),
            0);
  add("no_audio", bad / "silent.mov", good_lidar);
  fs::copy_file(good_lidar, bad / "signature.lvx");
  corrupt(bad / "signature.lvx", 0, "not_livox");
  add("bad_signature", good_video, bad / "signature.lvx");
  fs::copy_file(good_lidar, bad / "magic.lvx");
  corrupt(bad / "magic.lvx", 20, "\x01\x02\x03\x04");
  add("bad_magic", good_video, bad / "magic.lvx");
  fs::copy_file(good_lidar, bad / "truncated.lvx");
  fs::resize_file(bad / "truncated.lvx", fs::file_size(good_lidar) / 2 + 7);
  add("truncated_lvx", good_video, bad / "truncated.lvx");
  std::ofstream(bad / "empty.pcd")
      << "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\n"
         "COUNT 1 1 1\nWIDTH 0\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 0\nDATA ascii\n";
  add("empty_pcd", good_video, bad / "empty.pcd");
  std::ofstream(bad / "nan.csv") << "x,y,z\nnan,nan,nan\nnan,1,2\n";
  add("nan_points", good_video, bad / "nan.csv");
  {
    // A scan of the ground and a wall only: no anchor was placed.
    sim::ScanScene scene;
    scene.ground_height_m = 1.4;
    sim::ScanPlane wall;
    wall.point_m = {20.0, 0.0, 0.0};
    scene.walls.push_back(wall);
    sim::LivoxScanOptions o;
    o.duration_s = 0.5;
    sim::Rng rng(3);
    const auto scan = sim::simulate_livox_scan(scene, {}, o, rng);
    io::write_lvx(bad / "no_anchor.lvx", sim::mid70_device_info(), scan.frames);
  }
  add("no_anchor", good_video, bad / "no_anchor.lvx");
  io::write_manifest(bad / "manifest.csv", rows);

  // An existing store under the output name must survive whatever happens.
  const BuildConfig first = config("bad_out", "bad/manifest.csv");
  const BuildSummary s = build_dataset(first);
  EXPECT_EQ(s.built, 2);
  ASSERT_EQ(s.failed.size(), rows.size() - 2);
  const io::CsvTable rep = io::CsvTable::read(*root_ / "bad_out" / "report.csv");
  std::map<std::string, std::string> reason;
  for (size_t r = 0; r < rep.rows(); ++r)
    if (rep.cell(r, "status") == "failed") reason[rep.cell(r, "clip_id")] = rep.cell(r, "reason");
  auto expect_reason = [&](const std::string& id, const std::string& file, const std::string& why) {
    ASSERT_TRUE(reason.count(id)) << id << " did not fail";
    EXPECT_NE(reason[id].find(file), std::string::npos) << id << ": " << reason[id];
    EXPECT_NE(reason[id].find(why), std::string::npos) << id << ": " << reason[id];
  };
  expect_reason("missing_video", "nothing.mov", "no such file");
  expect_reason("unknown_material", "glass", "unknown material");
  expect_reason("truncated_mov", "truncated.mov", "truncated or corrupt");
  expect_reason("no_audio", "silent.mov", "no audio stream");
  expect_reason("bad_signature", "signature.lvx", "");
  expect_reason("bad_magic", "magic.lvx", "magic");
  expect_reason("truncated_lvx", "truncated.lvx", "");
  expect_reason("empty_pcd", "empty.pcd", "");
  expect_reason("nan_points", "nan.csv", "");
  expect_reason("no_anchor", "no_anchor.lvx", "no anchor cluster");
  const std::string store_before = read_text_file(*root_ / "bad_out" / "store.h5");
  // A manifest that cannot be read stops before anything is touched.
  std::ofstream(bad / "broken.csv") << "clip_id,colour\nx,red\n";
  EXPECT_THROW(build_dataset(config("bad_out", "bad/broken.csv")), Error);
  EXPECT_EQ(read_text_file(*root_ / "bad_out" / "store.h5"), store_before);
}

}  // namespace
}  // namespace fbd::dataset

namespace fbd::dataset {
namespace {

TEST_F(BuildTest, HandLabelsReplaceTheAutomaticOnesAndTimes) {
  const fs::path day = *root_ / "day";
  const io::Manifest m = io::read_manifest(day / "manifest.csv");
  const io::ManifestEntry& e = m.entries[1];
  const io::ClipTruth t = io::read_truth(day / "truth" / (e.clip_id + ".json"));
  const double onset = t.events.front().t_audio_arrival_s, contact = t.events.front().t_contact_s;
  std::ofstream labels(*root_ / "labels.csv");
  labels.precision(12);
  labels << "clip_id,t_onset_s,t_video_s\n" << e.clip_id << "," << onset << "," << contact << "\n";
  labels.close();
  // Without a rig and scans: distances from the manifest, intrinsics from defaults.
  io::ManifestEntry row = e;
  row.video = day / e.video;
  row.lidar.clear();
  io::write_manifest(day / "one.csv", {row});  // beside truth/, as a simulated day has it
  // Hand-drawn boxes: the truth track's boxes at a few frames, as a user would draw them.
  std::ofstream boxes(*root_ / "boxes.csv");
  boxes.precision(12);
  boxes << "clip_id,t_video_s,x,y,width,height\n";
  for (size_t k = 0; k < t.frames.size(); k += 6)
    if (t.frames[k].visible)
      boxes << e.clip_id << "," << t.frames[k].t_s << "," << t.frames[k].bbox[0] << ","
            << t.frames[k].bbox[1] << "," << t.frames[k].bbox[2] << "," << t.frames[k].bbox[3]
            << "\n";
  boxes.close();
  BuildConfig c = config("labelled", "day/one.csv");
  c.rig.clear();
  c.labels = *root_ / "labels.csv";
  c.boxes = *root_ / "boxes.csv";
  const BuildSummary s = build_dataset(c);
  ASSERT_TRUE(s.failed.empty()) << s.failed.front();
  io::H5Store store = io::H5Store::open_read(*root_ / "labelled" / "store.h5");
  const std::string g = "/sequences/" + e.clip_id;
  EXPECT_EQ(store.attr_enum(g, "video_time_source"), "manual");
  for (double v : store.read<double>(g + "/video_time_s")) EXPECT_NEAR(v, contact, 1e-9);
  const auto onsets = store.read<double>(g + "/onsets_s");
  ASSERT_EQ(onsets.size(), 1u);
  EXPECT_NEAR(onsets[0], onset, 1e-9);
  EXPECT_EQ(store.attr_string(g, "distance_source"), "manifest");
  // Masks confined to hand-drawn truth boxes agree well with the truth masks.
  EXPECT_GT(store.attr_double(g, "mask_iou"), 0.5);
  const std::string report = read_text_file(*root_ / "labelled" / "report.md");
  EXPECT_NE(report.find("No rig file was given"), std::string::npos) << report;
  std::ofstream(*root_ / "bad_boxes.csv") << "clip_id,t_video_s,x,y,width,height\nx,0.3,1,2,0,4\n";
  BuildConfig bad_boxes = c;
  bad_boxes.boxes = *root_ / "bad_boxes.csv";
  bad_boxes.out = *root_ / "labelled3";
  EXPECT_THROW(build_dataset(bad_boxes), Error);
  std::ofstream(*root_ / "bad_labels.csv") << "clip_id,t_onset_s,t_video_s\nx,0.3,0.5\n";
  c.labels = *root_ / "bad_labels.csv";
  c.out = *root_ / "labelled2";
  try {
    build_dataset(c);
    FAIL() << "accepted a collision seen after it was heard";
  } catch (const Error& err) {
    EXPECT_NE(std::string(err.what()).find("bad_labels.csv: line 2, column 't_video_s'"),
              std::string::npos)
        << err.what();
  }
}

}  // namespace
}  // namespace fbd::dataset
