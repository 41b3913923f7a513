#pragma once
// A small store in the builder's layout (dataset/store_schema.h), written in
// the test: sequences whose impact clips ring at the material's frequency,
// pairs whose audio holds a click or silence, and depth clips with a click
// distance / 343 m/s after the video sample. Every task can learn from it,
// and its answers are known.
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "fbd/core/seeded_draw.h"
#include "fbd/dataset/store_schema.h"
#include "fbd/io/h5_store.h"
#include "fbd/train/train_config.h"

namespace fbd::train::testing {

struct TinyStoreOptions {
  int sequences = 24;  // recordings, one sequence each; the last two are test
  int crop = 32;       // MAVNet needs a multiple of 32 for five down blocks
  int frames = 8;
  int impact_samples = 1024;
  int depth_samples = 4096;
  int video_sample = 480;  // of the depth clip
  int pairs_per_sequence = 4;
  bool multi = true;
  // frame_full and a sparse depth_map per sequence (task monodepth); 60
  // rows, so that the task must pad them to 64.
  bool depth_maps = true;
  int full_height = 60, full_width = 96;
  int schema_version = dataset::schema::kSchemaVersion;
  uint64_t seed = 7;
};

inline constexpr double kRateHz = 48000;
inline constexpr double kSoundMps = 343.21;  // 20 °C, as fbd-train's default

inline double tiny_distance_m(int sequence) {
  return 2.0 + 18.0 * ((sequence * 7) % 24) / 23.0;
}

inline void add_ring(std::vector<float>& audio, size_t at, int onset, double hz, double amplitude) {
  for (int i = 0; i < 400 && onset + i < static_cast<int>(audio.size() - at); ++i)
    audio[at + static_cast<size_t>(onset + i)] +=
        static_cast<float>(amplitude * std::exp(-i / 80.0) * std::sin(2 * M_PI * hz * i / kRateHz));
}

// Networks a few times smaller than the study's, for stores like this one:
// tests and the benchmark's quick run check the machinery, not the sizes.
inline void use_tiny_networks(TrainConfig& c) {
  c.audio_base_width = 8;
  c.audio_embedding_dim = 16;
  c.n_fft = 256;
  c.hop_samples = 64;
  c.n_mels = 16;
  c.down_channels = {8, 8, 16, 16, 16};
  c.encoder_channels = 8;
  c.residual_channels = 8;
  c.residual_blocks = 2;
}

inline void write_tiny_store(const std::filesystem::path& path, const TinyStoreOptions& o = {}) {
  namespace schema = dataset::schema;
  io::H5Store s = io::H5Store::create(path);
  s.set_attr("/", "format", std::string(schema::kFormat));
  s.set_attr("/", "schema_version", static_cast<int64_t>(o.schema_version));
  s.set_attr("/", "config", std::string("# tiny test store\n"));
  SeededDraw draw(o.seed);
  std::vector<std::string> ids;
  const size_t c = static_cast<size_t>(o.crop);
  for (int q = 0; q < o.sequences; ++q) {
    const std::string id = "rec" + std::to_string(q);
    ids.push_back(id);
    const std::string g = schema::sequence(id);
    s.create_group(g);
    const bool wood = q % 2 == 0;
    s.set_attr(g, "clip_id", id);
    s.set_attr(g, "split", std::string(q >= o.sequences - 2 ? "test" : "train"));
    s.set_attr(g, "object", std::string(wood ? "wooden_block" : "rubber_ball"));
    s.set_attr(g, "material", std::string(wood ? "wood" : "rubber"));
    s.set_attr(g, "motion", std::string("free_fall"));
    s.set_attr(g, "distance_m", tiny_distance_m(q));
    s.set_attr(g, "audio_rate_hz", static_cast<int64_t>(kRateHz));
    std::vector<double> t;
    for (int f = 0; f < o.frames; ++f) t.push_back(0.5 + f / 240.0);
    s.write(g + "/" + schema::kTimes, t, {t.size()});
    // A bright disc on grey, one frame after another lower in the crop.
    std::vector<uint8_t> frames(static_cast<size_t>(o.frames) * c * c * 3, 90),
        masks(frames.size() / 3, 0);
    for (int f = 0; f < o.frames; ++f)
      for (size_t y = 0; y < c; ++y)
        for (size_t x = 0; x < c; ++x) {
          const double dx = x - c / 2.0, dy = y - (6.0 + 2.0 * f);
          if (dx * dx + dy * dy > 25) continue;
          const size_t px = (static_cast<size_t>(f) * c + y) * c + x;
          masks[px] = 1;
          frames[px * 3] = wood ? 200 : 40, frames[px * 3 + 1] = 120,
                      frames[px * 3 + 2] = wood ? 40 : 220;
        }
    s.write(g + "/" + schema::kFramesCrop, frames, {static_cast<uint64_t>(o.frames), c, c, 3});
    s.write(g + "/" + schema::kMaskCrop, masks, {static_cast<uint64_t>(o.frames), c, c});
    std::vector<float> impact(static_cast<size_t>(o.impact_samples), 0.0f);
    add_ring(impact, 0, 480 + static_cast<int>(draw.index(40)), wood ? 2400 : 600, 0.5);
    s.write(g + "/" + schema::kImpactAudio, impact, {impact.size()});
    if (o.depth_maps) {
      // A ground plane under a sky: depth grows towards the horizon, and
      // the image's brightness and colour say how far (a learnable scene).
      const size_t h = static_cast<size_t>(o.full_height), w = static_cast<size_t>(o.full_width);
      std::vector<uint8_t> full(h * w * 3);
      std::vector<float> depth(h * w, 0.0f);
      for (size_t y = 0; y < h; ++y)
        for (size_t x = 0; x < w; ++x) {
          const double v = static_cast<double>(y) / static_cast<double>(h);  // 0 top, 1 bottom
          const double d = 3.0 + 25.0 * (1 - v) * (1 - v);
          full[(y * w + x) * 3] = static_cast<uint8_t>(40 + 200 * v);
          full[(y * w + x) * 3 + 1] = static_cast<uint8_t>(120 + 60 * std::sin(0.3 * x));
          full[(y * w + x) * 3 + 2] = static_cast<uint8_t>(220 - 180 * v);
          if ((x + y + static_cast<size_t>(q)) % 3 == 0) depth[y * w + x] = static_cast<float>(d);
        }
      s.write(g + "/" + schema::kFrameFull, full, {h, w, 3});
      s.write(g + "/" + schema::kDepthMap, depth, {h, w});
    }
    const double t_video = t[4];
    s.write(g + "/" + schema::kVideoTimeFps, std::vector<int32_t>{240, 60}, {2});
    s.write(g + "/" + schema::kVideoTime, std::vector<double>{t_video, t_video}, {2});
    s.write(g + "/" + schema::kOnsets,
            std::vector<double>{t_video + tiny_distance_m(q) / kSoundMps}, {1});
  }
  s.write_strings(schema::kSequenceIndex, ids);

  // Pairs, depth samples and multi pairs of each split.
  for (const std::string split : {"train", "test"}) {
    std::vector<int16_t> flow;
    std::vector<uint8_t> mask, label;
    std::vector<float> audio, depth_audio, distance;
    std::vector<int32_t> kind, frame, sequence, depth_video, depth_fps, depth_sequence;
    std::vector<uint8_t> oracle;
    for (int q = 0; q < o.sequences; ++q) {
      if ((q >= o.sequences - 2) != (split == "test")) continue;
      const bool wood = q % 2 == 0;
      for (int p = 0; p < 2 * o.pairs_per_sequence; ++p) {
        const bool valid = p % 2 == 0;
        const int f = 1 + p % (o.frames - 1);
        for (size_t y = 0; y < c; ++y)
          for (size_t x = 0; x < c; ++x) {
            const double dx = x - c / 2.0, dy = y - (6.0 + 2.0 * f);
            const bool in = dx * dx + dy * dy <= 25;
            flow.push_back(0);
            flow.push_back(
                static_cast<int16_t>(in ? -2 * 64 : 0));  // 2 px up to the previous frame
            mask.push_back(valid && in ? 1 : 0);
          }
        std::vector<float> a(static_cast<size_t>(o.impact_samples), 0.0f);
        for (auto& v : a) v = static_cast<float>(0.01 * (draw.unit() - 0.5));
        if (valid) add_ring(a, 0, 400 + static_cast<int>(draw.index(200)), wood ? 2400 : 600, 0.5);
        audio.insert(audio.end(), a.begin(), a.end());
        label.push_back(valid ? 1 : 0);
        kind.push_back(valid ? 0 : 1);
        frame.push_back(f);
        sequence.push_back(q);
      }
      for (int fps : {240, 60}) {
        std::vector<float> a(static_cast<size_t>(o.depth_samples), 0.0f);
        for (auto& v : a) v = static_cast<float>(0.01 * (draw.unit() - 0.5));
        const int onset = o.video_sample +
                          static_cast<int>(std::lround(tiny_distance_m(q) / kSoundMps * kRateHz));
        add_ring(a, 0, onset, wood ? 2400 : 600, 0.5);
        depth_audio.insert(depth_audio.end(), a.begin(), a.end());
        depth_video.push_back(o.video_sample);
        depth_fps.push_back(fps);
        distance.push_back(static_cast<float>(tiny_distance_m(q)));
        depth_sequence.push_back(q);
        oracle.push_back(0);
      }
    }
    const uint64_t n = label.size();
    const std::string pg = schema::pairs(split);
    s.create_group(pg);
    s.write(pg + "/" + schema::kFlow, flow, {n, c, c, 2});
    s.write(pg + "/" + schema::kMask, mask, {n, c, c});
    s.write(pg + "/" + schema::kAudio, audio, {n, static_cast<uint64_t>(o.impact_samples)});
    s.write(pg + "/" + schema::kLabel, label, {n});
    s.write(pg + "/" + schema::kKind, kind, {n});
    s.write(pg + "/" + schema::kFrame, frame, {n});
    s.write(pg + "/" + schema::kSequence, sequence, {n});
    s.write(pg + "/" + schema::kAudioSequence, sequence, {n});
    const uint64_t d = distance.size();
    const std::string dg = schema::depth(split);
    s.create_group(dg);
    s.write(dg + "/audio", depth_audio, {d, static_cast<uint64_t>(o.depth_samples)});
    s.write(dg + "/video_sample", depth_video, {d});
    s.write(dg + "/fps", depth_fps, {d});
    s.write(dg + "/distance_m", distance, {d});
    s.write(dg + "/sequence", depth_sequence, {d});
    s.write(dg + "/oracle_video_time", oracle, {d});
    if (o.multi) {
      // Four composed pairs reusing the first pairs' images and audio.
      const std::string mg = schema::multi(split);
      s.create_group(mg);
      const uint64_t m = 4, per = c * c;
      std::vector<uint8_t> rgb(m * per * 3, 90);
      s.write(mg + "/" + schema::kRgb, rgb, {m, c, c, 3});
      s.write(mg + "/" + schema::kFlow,
              std::vector<int16_t>(flow.begin(), flow.begin() + m * per * 2), {m, c, c, 2});
      s.write(mg + "/" + schema::kMask, std::vector<uint8_t>(mask.begin(), mask.begin() + m * per),
              {m, c, c});
      s.write(mg + "/" + schema::kAudio,
              std::vector<float>(audio.begin(),
                                 audio.begin() + m * static_cast<uint64_t>(o.impact_samples)),
              {m, static_cast<uint64_t>(o.impact_samples)});
      s.write(mg + "/" + schema::kLabel, std::vector<uint8_t>(label.begin(), label.begin() + m),
              {m});
      s.write(mg + "/" + schema::kKind, std::vector<int32_t>(kind.begin(), kind.begin() + m), {m});
      s.write(mg + "/" + schema::kFrame, std::vector<int32_t>(frame.begin(), frame.begin() + m),
              {m});
      s.write(mg + "/" + schema::kSequence,
              std::vector<int32_t>(sequence.begin(), sequence.begin() + m), {m});
      s.write(mg + "/multi_sequence", std::vector<int32_t>{0, 0, 1, 1}, {m});
      s.write(mg + "/seq_similar", std::vector<uint8_t>{1, 0}, {2});
    }
  }
  s.commit();
}

}  // namespace fbd::train::testing
