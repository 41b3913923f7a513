#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

#include "../support/temp_dir.h"
#include "fbd/core/error.h"
#include "fbd/io/audio_file.h"
#include "fbd/io/csv.h"
#include "fbd/io/manifest.h"

namespace fbd::io {
namespace {

using fbd::testing::TempDir;

std::string error_of(const std::function<void()>& fn) {
  try {
    fn();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(Csv, ParsesQuotesCrlfAndBlankLines) {
  const auto t = CsvTable::parse("a,b,c\r\n1,\"x, \"\"y\"\"\",3\r\n\r\n4,\"multi\nline\",6\n", "mem.csv");
  ASSERT_EQ(t.rows(), 2u);
  EXPECT_EQ(t.cell(0, "b"), "x, \"y\"");
  EXPECT_EQ(t.cell(1, "b"), "multi\nline");
  EXPECT_EQ(t.line_of(1), 4u);
  EXPECT_DOUBLE_EQ(*t.number(1, "c"), 6.0);
  CsvWriter w({"name", "note"});
  w.add_row({"a,b", "say \"hi\""});
  EXPECT_EQ(w.str(), "name,note\n\"a,b\",\"say \"\"hi\"\"\"\n");
}

TEST(Csv, ErrorsNameTheLineAndColumn) {
  EXPECT_NE(error_of([] { CsvTable::parse("a,b\n1,2\n3\n", "m.csv"); }).find("m.csv: line 3: 1 fields"),
            std::string::npos);
  const auto t = CsvTable::parse("a,b\n1,x2\n", "m.csv");
  EXPECT_NE(error_of([&] { t.number(0, "b"); }).find("m.csv: line 2, column 'b': 'x2' is not a number"),
            std::string::npos);
  EXPECT_NE(error_of([] { CsvTable::parse("", "e.csv"); }).find("empty CSV"), std::string::npos);
  EXPECT_NE(error_of([] { CsvTable::parse("a,a\n", "d.csv"); }).find("duplicate column"), std::string::npos);
}

TEST(Manifest, RoundTripAndResolution) {
  TempDir dir;
  std::vector<ManifestEntry> entries(2);
  entries[0].clip_id = "c0";
  entries[0].video = "clips/c0.mov";
  entries[0].lidar = "lidar/c0.lvx";
  entries[0].material = "wood";
  entries[1].clip_id = "c1";
  entries[1].video = "clips/c1.mov";
  entries[1].distance_m = 12.25;
  entries[1].split = "test";
  entries[1].anchor_azimuth_deg = -3.5;
  entries[1].scene = "court 2";
  const auto path = dir / "manifest.csv";
  write_manifest(path, entries);
  const Manifest m = read_manifest(path);
  ASSERT_EQ(m.entries.size(), 2u);
  EXPECT_FALSE(m.entries[0].distance_m);
  EXPECT_DOUBLE_EQ(*m.entries[1].distance_m, 12.25);
  EXPECT_DOUBLE_EQ(*m.entries[1].anchor_azimuth_deg, -3.5);
  EXPECT_EQ(m.entries[1].split, "test");
  EXPECT_EQ(m.entries[0].scene, "");
  EXPECT_EQ(m.entries[1].scene, "court 2");
  EXPECT_EQ(m.resolve(m.entries[0].video), dir.path() / "clips/c0.mov");
  EXPECT_EQ(m.entries[1].line, 3u);
}

TEST(Manifest, BadManifestsGiveLineAndColumn) {
  TempDir dir;
  auto check = [&](const std::string& text, const std::string& expect) {
    const auto path = dir / "m.csv";
    std::ofstream(path) << text;
    const std::string msg = error_of([&] { read_manifest(path); });
    EXPECT_NE(msg.find(expect), std::string::npos) << "got: " << msg;
    EXPECT_NE(msg.find("m.csv"), std::string::npos) << "got: " << msg;
  };
  check("clip_id,distance_m\nc0,3\n", "missing column 'video'");
  check("clip_id,video,distance_m,colour\nc0,a.mov,3,red\n", "unknown column(s): colour");
  check("clip_id,video,distance_m\nc0,a.mov,3\nc0,b.mov,4\n", "line 3, column 'clip_id': duplicate");
  check("clip_id,video,distance_m\nc0,a.mov,-2\n", "line 2, column 'distance_m': distance must be positive");
  check("clip_id,video,distance_m\nc0,a.mov,\n", "neither distance_m nor a lidar scan");
  check("clip_id,video,distance_m,split\nc0,a.mov,2,val\n", "column 'split'");
  check("clip_id,video,distance_m\nc0,a.mov,far\n", "'far' is not a number");
}

TEST(AudioFile, WavRoundTripResampleAndErrors) {
  TempDir dir;
  AudioBuffer a;
  a.sample_rate_hz = 44100;
  a.samples.resize(44100);
  for (size_t i = 0; i < a.samples.size(); ++i) a.samples[i] = 0.5f * std::sin(2 * M_PI * 1000.0 * i / 44100);
  write_wav(dir / "tone.wav", a);
  const AudioBuffer b = read_audio_file(dir / "tone.wav");
  EXPECT_EQ(b.sample_rate_hz, 44100);
  ASSERT_EQ(b.samples.size(), a.samples.size());
  EXPECT_NEAR(b.samples[1000], a.samples[1000], 1.0 / 16384);
  // Resampling keeps frequency and amplitude: count zero crossings over 1 s.
  const AudioBuffer r = resample(b, 48000);
  EXPECT_NEAR(static_cast<double>(r.samples.size()), 48000.0, 1.0);
  int crossings = 0;
  for (size_t i = 1000; i + 1000 < r.samples.size(); ++i)
    crossings += (r.samples[i - 1] < 0) != (r.samples[i] < 0);
  EXPECT_NEAR(crossings, 2000 * (46000.0 / 48000.0), 4);
  float peak = 0;
  for (size_t i = 1000; i + 1000 < r.samples.size(); ++i) peak = std::max(peak, std::abs(r.samples[i]));
  EXPECT_NEAR(peak, 0.5, 0.01);
  EXPECT_NE(error_of([&] { read_audio_file(dir / "none.wav"); }).find("no such file"), std::string::npos);
  std::ofstream(dir / "bad.wav") << "RIFF????WAVEjunk";
  EXPECT_NE(error_of([&] { read_audio_file(dir / "bad.wav"); }).find("bad.wav"), std::string::npos);
}

TEST(AudioFile, ReadsFilesWrittenByOtherTools) {
  if (!fbd::testing::have_program("ffmpeg")) GTEST_SKIP() << "ffmpeg CLI not installed";
  TempDir dir;
  // A stereo FLAC from another tool: left and right differ, the reader mixes to mono.
  const auto path = dir / "stereo.flac";
  ASSERT_EQ(fbd::testing::run_quiet("ffmpeg -nostdin -y -f lavfi -i \"aevalsrc=0.4|0.2:s=22050:d=0.5\" " +
                                    path.string()), 0);
  const AudioBuffer a = read_audio_file(path);
  EXPECT_EQ(a.sample_rate_hz, 22050);
  EXPECT_NEAR(a.duration_s(), 0.5, 0.01);
  EXPECT_NEAR(a.samples[5000], 0.3, 1e-3);
}

}  // namespace
}  // namespace fbd::io
