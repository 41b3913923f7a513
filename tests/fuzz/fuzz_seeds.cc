// Writes the seed corpora of the harnesses with the project's own writers:
// fuzz_seeds <folder> makes <folder>/<harness>/ for each harness. Run at fuzz
// time (scripts/fuzz.sh), so no binary seed is committed. Every file is small:
// libFuzzer mutates bytes, and a seed much over -max_len is cut.
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <opencv2/core.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "fbd/core/config_text.h"
#include "fbd/core/error.h"
#include "fbd/io/audio_file.h"
#include "fbd/io/csv.h"
#include "fbd/io/h5_store.h"
#include "fbd/io/lvx.h"
#include "fbd/io/manifest.h"
#include "fbd/io/media_writer.h"
#include "fbd/io/rig.h"
#include "fbd/io/truth.h"

namespace fs = std::filesystem;
using namespace fbd::io;

namespace {

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

void save(const fs::path& p, const std::string& bytes) {
  std::ofstream out(p, std::ios::binary);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

// The harnesses that read several formats take a selector byte first.
void save_with_selector(const fs::path& p, char selector, const fs::path& from) {
  save(p, std::string(1, selector) + slurp(from));
  fs::remove(from);
}

void media(const fs::path& dir) {
  struct Clip {
    const char* name;
    AudioCodec codec;
    int rotation;
    bool capture_tag;
  };
  for (const Clip& c : {Clip{"aac.mp4", AudioCodec::kAac, 0, false},
                        Clip{"pcm_rot90.mov", AudioCodec::kPcm, 90, false},
                        Clip{"slowmo.mp4", AudioCodec::kAac, 0, true},
                        Clip{"silent.mp4", AudioCodec::kNone, 270, false}}) {
    MediaWriterConfig cfg;
    cfg.width = 32;
    cfg.height = 16;
    cfg.frame_rate = {30, 1};
    cfg.crf = 40;
    cfg.audio_codec = c.codec;
    cfg.sample_rate_hz = 8000;
    cfg.audio_bitrate_bps = 16000;
    cfg.rotation_deg = c.rotation;
    cfg.encoder_threads = 1;
    if (c.capture_tag) cfg.metadata["com.android.capture.fps"] = "240.000000";
    MediaWriter w(dir / c.name, cfg);
    std::vector<float> tone(8000 / 30);
    for (int f = 0; f < 6; ++f) {
      w.write_frame(cv::Mat(16, 32, CV_8UC3, cv::Scalar(40 * f, 255 - 40 * f, 128)));
      for (size_t i = 0; i < tone.size(); ++i) tone[i] = 0.3f * std::sin(0.2f * (i + f));
      if (c.codec != AudioCodec::kNone) w.write_audio(tone.data(), tone.size());
    }
    w.finish();
  }
}

void audio(const fs::path& dir) {
  AudioBuffer a;
  a.sample_rate_hz = 8000;
  for (int i = 0; i < 400; ++i) a.samples.push_back(0.5f * std::sin(0.05f * i));
  write_wav(dir / "pcm16.wav", a);
  write_wav(dir / "float.wav", a, true);
  a.channels = 2;
  write_wav(dir / "stereo.wav", a);
}

std::vector<LidarFrame> frames(int count, int points) {
  std::vector<LidarFrame> out;
  for (int f = 0; f < count; ++f) {
    LidarFrame fr;
    fr.frame_index = f;
    fr.timestamp_ns = 50'000'000ull * f;
    for (int i = 0; i < points; ++i)
      fr.points.push_back({1.0f + 0.01f * i, 0.1f * f, i % 7 ? 0.2f : 0.0f, uint8_t(i)});
    out.push_back(fr);
  }
  return out;
}

// A little-endian byte writer for the LVX2 layout (docs/lidar-formats.md),
// which we read but do not write.
struct Bytes {
  std::string b;
  void put(uint64_t v, int n) {
    for (int i = 0; i < n; ++i) b.push_back(static_cast<char>(v >> (8 * i)));
  }
  void f32(float v) {
    uint32_t bits;
    std::memcpy(&bits, &v, 4);
    put(bits, 4);
  }
  void text(std::string s, size_t n) {
    s.resize(n, '\0');
    b += s;
  }
};

std::string lvx2() {
  Bytes w;
  w.text("livox_tech", 16);
  w.put(2, 1), w.put(0, 1), w.put(0, 1), w.put(0, 1);
  w.put(0xAC0EA767u, 4);
  w.put(50, 4);  // frame duration
  w.put(1, 1);   // one device
  w.text("47MDL9T0020193", 16);
  w.text("", 16);
  w.put(0xC0A8010B, 4), w.put(8, 1), w.put(9, 1), w.put(1, 1);
  for (float v : {0.0f, 0.0f, 90.0f, 0.0f, 0.0f, 1.0f}) w.f32(v);
  for (uint64_t index = 0; index < 2; ++index) {
    const size_t frame_at = w.b.size();
    w.put(0, 8), w.put(0, 8), w.put(index, 8);
    for (uint8_t type : {1, 2, 3, 0}) {
      const uint32_t length = type == 1 ? 14 : type == 2 ? 8 : type == 3 ? 10 : 24;
      w.put(0, 1), w.put(0xC0A8010B, 4), w.put(8, 1), w.put(0, 1);
      w.put(1000 * index + type, 8), w.put(0, 2), w.put(type, 1), w.put(length, 4);
      w.put(0, 1), w.put(0, 4);
      w.text(std::string(length, '\x11'), length);
    }
    for (int i = 0; i < 8; ++i) {
      w.b[frame_at + i] = static_cast<char>(uint64_t(frame_at) >> (8 * i));
      w.b[frame_at + 8 + i] = static_cast<char>(uint64_t(w.b.size()) >> (8 * i));
    }
  }
  return w.b;
}

void lvx(const fs::path& dir) {
  LidarDeviceInfo d;
  d.lidar_sn = "3GGDJ6K00200101";
  write_lvx(dir / "v11.lvx", d, frames(2, 96));
  d.extrinsic = {true, 1.0f, -2.0f, 90.0f, 0.1f, 0.2f, 1.5f};
  write_lvx(dir / "v11_extrinsic_padded.lvx", d, frames(3, 50));
  std::string v10 = slurp(dir / "v11.lvx");
  v10[17] = 0;  // minor version 0: the v1.0 layout shares the v1.1 headers
  save(dir / "v10.lvx", v10);
  save(dir / "v2.lvx2", lvx2());
}

void point_clouds(const fs::path& dir) {
  PointCloud c;
  const std::vector<LidarFrame> one = frames(1, 12);
  for (const auto& p : one[0].points)
    if (!is_no_return(p)) c.points.push_back(p);
  write_point_cloud_pcd(dir / "c.pcd", c);
  save_with_selector(dir / "pcd", 0, dir / "c.pcd");
  write_point_cloud_ply(dir / "c.ply", c);
  save_with_selector(dir / "ply", 1, dir / "c.ply");
  write_point_cloud_csv(dir / "c.csv", c);
  save_with_selector(dir / "csv", 2, dir / "c.csv");
  LidarDeviceInfo d;
  write_lvx(dir / "c.lvx", d, frames(1, 96));
  save_with_selector(dir / "lvx", 3, dir / "c.lvx");
}

std::vector<ManifestEntry> entries() {
  std::vector<ManifestEntry> out(3);
  out[0].clip_id = "ball_0001";
  out[0].video = "clips/ball_0001.mp4";
  out[0].distance_m = 12.5;
  out[0].object = "ball", out[0].material = "wood", out[0].split = "train";
  out[1].clip_id = "hammer,\"2\"";
  out[1].video = "clips/h2.mov";
  out[1].lidar = "scans/h2.lvx";
  out[1].anchor_azimuth_deg = -3.5, out[1].anchor_elevation_deg = 1.25;
  out[1].split = "test";
  out[2].clip_id = "walk";
  out[2].video = "/abs/walk.mp4";
  out[2].distance_m = 30;
  out[2].motion = "walk", out[2].environment = "outdoor";
  return out;
}

void manifest(const fs::path& dir) {
  write_manifest(dir / "manifest.csv", entries());
}

void overrides(const fs::path& dir) {
  CsvWriter labels({"clip_id", "t_onset_s", "t_video_s"});
  labels.add_row({"ball_0001", "1.25", "1.2"});
  labels.add_row({"ball_0001", "0.5", ""});
  labels.add_row({"walk", "3", "2.95"});
  save(dir / "labels", std::string(1, 0) + labels.str());
  CsvWriter boxes({"clip_id", "t_video_s", "x", "y", "width", "height"});
  boxes.add_row({"ball_0001", "1.0", "10", "20", "30", "40"});
  boxes.add_row({"ball_0001", "0.5", "12", "22", "28", "38"});
  save(dir / "boxes", std::string(1, 1) + boxes.str());
}

void rig(const fs::path& dir) {
  Rig r;
  r.has_av_offset = true;
  r.av_offset_s = 0.012, r.av_offset_spread_s = 0.002;
  r.cameras.push_back(default_intrinsics(640, 360, 67.0, 2.0));
  r.cameras.back().name = "640x360_zoom2";
  r.cameras.back().rolling_shutter_readout_s = 0.01;
  r.cameras.push_back(default_intrinsics(1280, 720, 67.0));
  r.cameras.back().name = "1280x720";
  r.default_camera = "1280x720";
  r.clip_camera["ball_0001"] = "640x360_zoom2";
  r.lidar_to_camera_translation_m = {0.1, -0.05, 0.02};
  write_rig(dir / "rig.toml", r);
}

void config(const fs::path& dir, const fs::path& source) {
  fbd::ConfigText t;
  t.comment("the options of tests/fuzz/fuzz_config.cc");
  t.add("out", std::string("runs/a b"));
  t.add("method", "mono");
  t.add("batch", 16);
  t.add("seed", 7);
  t.add("learning-rate", 3e-4);
  t.add("clips", uint64_t{12});
  t.add("flag", true);
  t.add("distance-bands-m", std::vector<double>{5, 10.5, 30});
  t.add("fps", std::vector<int>{30, 60, 240});
  t.add("names", std::vector<std::string>{"a", "b,c", "d\"e"});
  save(dir / "command.toml", std::string(1, 0) + t.str());
  // The build settings as a store keeps them: every key of the command's
  // default config file, uncommented.
  std::istringstream defaults(slurp(source / "configs" / "fbd-build-dataset.toml"));
  std::string line, build;
  while (std::getline(defaults, line))
    build += (line.rfind("# ", 0) == 0 && line.find(" = ") != std::string::npos &&
              std::islower(static_cast<unsigned char>(line[2])))
                 ? line.substr(2) + "\n"
                 : line + "\n";
  save(dir / "build-settings.toml", std::string(1, 2) + build);
  for (const auto& e : fs::directory_iterator(source / "experiments"))
    if (e.path().extension() == ".toml")
      save(dir / ("experiment-" + e.path().filename().string()),
           std::string(1, 1) + slurp(e.path()));
}

void truth(const fs::path& dir) {
  ClipTruth t;
  t.entry = entries()[0];
  t.fps = 240, t.width = 640, t.height = 360;
  t.shake_px = 1.5, t.clutter = true;
  t.distance_m = 12.5, t.anchor_range_m = 12.1;
  t.anchor_center_m = {0.1, 0.5, 12};
  TruthEvent e;
  e.kind = "bounce", e.t_contact_s = 1.2, e.t_audio_arrival_s = 1.24, e.distance_m = 12.5;
  e.position_m = {0.1, 0.6, 12.4}, e.audible = true, e.sound = "synth:wood";
  t.events = {e, e};
  t.events[1].body = 1, t.events[1].t_contact_s = 1.5;
  t.distractor_sounds.push_back({"footstep", 0.7, 4.0});
  t.frames.push_back({0.0, {1, 2, 3, 4}, true});
  t.frames.push_back({1.0 / 240, {0, 0, 0, 0}, false});
  t.mask_file = "ball_0001_masks.png";
  write_truth(dir / "truth.json", t);
}

void store(const fs::path& dir) {
  H5Store s = H5Store::create(dir / "store.h5");
  s.set_attr("/", "format", std::string("fbd-store"));
  s.set_attr("/", "schema_version", int64_t{2});
  s.set_attr("/", "tool", std::string("fbd-build-dataset 0.1"));
  s.create_group("/sequences/ball_0001");
  s.write<double>("/sequences/ball_0001/t_video_s", {0.0, 1.0 / 240, 2.0 / 240}, {3});
  s.write<uint8_t>("/sequences/ball_0001/mask_crop", std::vector<uint8_t>(2 * 4 * 4, 1), {2, 4, 4});
  s.append<int16_t>("/pairs/train/flow", std::vector<int16_t>(2 * 2 * 2, -3), {2, 2, 2});
  s.set_attr("/pairs/train/flow", "flow_scale_px", 0.05);
  s.write_strings("/index/sequences", {"ball_0001", "ball_0002"});
  s.set_attr("/index/sequences", "note", std::string("sequence ids"));
  s.set_enum_attr("/sequences/ball_0001", "kind", "bounce", {"bounce", "settle"});
  s.commit();
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: fuzz_seeds <out folder> <source folder>\n");
    return 2;
  }
  const fs::path out = argv[1], source = argv[2];
  try {
    const std::pair<const char*, std::function<void(const fs::path&)>> makers[] = {
        {"media", media},       {"audio_file", audio},
        {"lvx", lvx},           {"point_cloud", point_clouds},
        {"manifest", manifest}, {"overrides", overrides},
        {"rig", rig},           {"config", [&](const fs::path& d) { config(d, source); }},
        {"truth", truth},       {"h5_store", store},
    };
    for (const auto& [name, make] : makers) {
      fs::remove_all(out / name);
      fs::create_directories(out / name);
      make(out / name);
    }
  } catch (const fbd::Error& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
  return 0;
}
