#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <functional>
#include <iterator>
#include <numeric>

#include <opencv2/imgcodecs.hpp>
#include "../support/temp_dir.h"
#include "fbd/core/error.h"
#include "fbd/io/media_reader.h"
#include "fbd/io/media_writer.h"

namespace fbd::io {
namespace {

using fbd::testing::TempDir;
constexpr int kRate = 48000;

// A dark clip with one bright flash frame and a click in the audio at the
// flash frame's time: the recording of a perfectly synchronized event.
struct FlashClip {
  int64_t flash_frame = 100;
  int frames = 240;
  std::vector<float> audio;
  int64_t click_sample = 0;
};

FlashClip write_flash_clip(const std::filesystem::path& path, AudioCodec codec) {
  FlashClip clip;
  MediaWriterConfig cfg;
  cfg.width = 160;
  cfg.height = 96;
  cfg.frame_rate = {240, 1};
  cfg.audio_codec = codec;
  cfg.preset = "ultrafast";
  MediaWriter w(path, cfg);
  clip.click_sample = clip.flash_frame * kRate / 240;
  clip.audio.assign(static_cast<size_t>(clip.frames * kRate / 240), 0.0f);
  // A short windowed tone burst centred on the flash: band-limited, so AAC keeps its shape.
  for (int i = -96; i <= 96; ++i) {
    const double w_ = 0.5 + 0.5 * std::cos(M_PI * i / 96.0);
    clip.audio[static_cast<size_t>(clip.click_sample + i)] =
        static_cast<float>(0.8 * w_ * std::cos(2 * M_PI * 3000.0 * i / kRate));
  }
  const size_t per_frame = kRate / 240;
  for (int f = 0; f < clip.frames; ++f) {
    cv::Mat img(cfg.height, cfg.width, CV_8UC3, cv::Scalar::all(f == clip.flash_frame ? 240 : 20));
    w.write_frame(img);
    w.write_audio(clip.audio.data() + f * per_frame, per_frame);
  }
  w.finish();
  return clip;
}

// Lag (in samples) that best aligns `decoded` (starting at t_start_s) with `original` (starting at
// 0).
int64_t best_lag(const AudioTrack& decoded, const std::vector<float>& original, int64_t centre,
                 int search) {
  const int64_t offset = std::llround(decoded.t_start_s * kRate);
  double best = -1e30;
  int64_t best_lag = 0;
  for (int lag = -search; lag <= search; ++lag) {
    double acc = 0;
    for (int64_t i = centre - 400; i <= centre + 400; ++i) {
      const int64_t j = i - offset + lag;  // decoded index that should hold original[i]
      if (j < 0 || j >= static_cast<int64_t>(decoded.samples.size())) continue;
      acc += original[static_cast<size_t>(i)] * decoded.samples[static_cast<size_t>(j)];
    }
    if (acc > best) best = acc, best_lag = lag;
  }
  return best_lag;
}

void expect_av_aligned(const std::filesystem::path& path, const FlashClip& clip) {
  MediaReader reader(path);
  ASSERT_TRUE(reader.has_audio());
  const auto frames = reader.read_video();
  ASSERT_EQ(static_cast<int>(frames.size()), clip.frames);
  size_t flash = 0;
  for (size_t i = 0; i < frames.size(); ++i)
    if (cv::mean(frames[i].bgr)[0] > cv::mean(frames[flash].bgr)[0]) flash = i;
  EXPECT_EQ(static_cast<int64_t>(flash), clip.flash_frame);
  EXPECT_NEAR(frames[flash].t_s, clip.flash_frame / 240.0, 1e-6);
  const AudioTrack audio = reader.read_audio(kRate);
  EXPECT_EQ(audio.sample_rate_hz, kRate);
  EXPECT_LE(std::abs(best_lag(audio, clip.audio, clip.click_sample, 3000)), 1)
      << "audio shifted against video (encoder priming not honoured?)";
}

TEST(Media, MovAacKeepsAudioVideoAlignmentWithinOneSample) {
  TempDir dir;
  const auto path = dir / "flash.mov";
  const FlashClip clip = write_flash_clip(path, AudioCodec::kAac);
  expect_av_aligned(path, clip);
  const auto info = probe_media(path);
  EXPECT_EQ(info.audio->codec, "aac");
  EXPECT_EQ(info.video->codec, "h264");
}

TEST(Media, Mp4LosslessAudioKeepsAlignmentWithinOneSample) {
  // FFmpeg 5.1 cannot mux raw PCM into MP4; ALAC is its lossless equivalent there.
  TempDir dir;
  const auto path = dir / "flash.mp4";
  const FlashClip clip = write_flash_clip(path, AudioCodec::kAlac);
  expect_av_aligned(path, clip);
  EXPECT_THROW(MediaWriter(dir / "x.mp4",
                           [] {
                             MediaWriterConfig c;
                             c.audio_codec = AudioCodec::kPcm;
                             return c;
                           }()),
               Error);
}

TEST(Media, MovPcmKeepsAlignmentAndSamplesExactly) {
  TempDir dir;
  const auto path = dir / "flash_pcm.mov";
  const FlashClip clip = write_flash_clip(path, AudioCodec::kPcm);
  expect_av_aligned(path, clip);
  const AudioTrack audio = MediaReader(path).read_audio(kRate);
  const int64_t i = clip.click_sample - audio.sample_at(0.0);
  EXPECT_NEAR(
      audio.samples[static_cast<size_t>(clip.click_sample - std::llround(audio.t_start_s * kRate))],
      clip.audio[static_cast<size_t>(clip.click_sample)], 1.0 / 16000);
  (void)i;
}

TEST(Media, VariableFrameRateKeepsRealTimestamps) {
  TempDir dir;
  const auto path = dir / "vfr.mov";
  MediaWriterConfig cfg;
  cfg.width = 64;
  cfg.height = 48;
  cfg.audio_codec = AudioCodec::kNone;
  cfg.preset = "ultrafast";
  std::vector<double> times;
  double t = 0;
  for (int i = 0; i < 60; ++i) {
    times.push_back(t);
    t += (i % 3 == 0) ? 1.0 / 240 : (i % 3 == 1 ? 1.0 / 120 : 1.0 / 60);
  }
  {
    MediaWriter w(path, cfg);
    for (size_t i = 0; i < times.size(); ++i)
      w.write_frame(cv::Mat(48, 64, CV_8UC3, cv::Scalar::all(static_cast<double>(i * 4))),
                    times[i]);
    w.finish();
  }
  MediaReader reader(path);
  const auto frames = reader.read_video();
  ASSERT_EQ(frames.size(), times.size());
  for (size_t i = 0; i < times.size(); ++i) EXPECT_NEAR(frames[i].t_s, times[i], 2e-5) << i;
  const auto packet_times = reader.frame_times_s();
  ASSERT_EQ(packet_times.size(), times.size());
  for (size_t i = 0; i < times.size(); ++i) EXPECT_NEAR(packet_times[i], times[i], 2e-5);
  EXPECT_THROW(reader.read_audio(), Error);  // no audio stream: a clear error
}

TEST(Media, WindowDecodeReturnsOnlyTheFramesNeeded) {
  TempDir dir;
  const auto path = dir / "window.mov";
  write_flash_clip(path, AudioCodec::kAac);
  MediaReader reader(path);
  const auto all = reader.read_video();
  const auto window = reader.read_video(0.5, 0.6);
  ASSERT_FALSE(window.empty());
  EXPECT_GE(window.front().t_s, 0.5 - 1e-9);
  EXPECT_LE(window.back().t_s, 0.6 + 1e-9);
  EXPECT_EQ(window.size(), 25u);  // frames 120..144 at 240 fps
  for (const auto& f : window) {
    const auto idx = static_cast<size_t>(std::llround(f.t_s * 240));
    EXPECT_NEAR(all[idx].t_s, f.t_s, 1e-9);
    EXPECT_LT(cv::norm(all[idx].bgr, f.bgr, cv::NORM_INF), 3.0);
  }
  const AudioTrack a = reader.read_audio(kRate, 0.4, 0.45);
  EXPECT_NEAR(a.t_start_s, 0.4, 1.0 / kRate);
  EXPECT_NEAR(a.duration_s(), 0.05, 2.0 / kRate);
}

TEST(Media, AndroidCaptureRateTagMapsPlaybackTimeToCaptureTime) {
  TempDir dir;
  const auto path = dir / "android.mp4";
  MediaWriterConfig cfg;
  cfg.width = 64;
  cfg.height = 48;
  cfg.frame_rate = {30, 1};  // playback timeline
  cfg.preset = "ultrafast";
  cfg.metadata["com.android.capture.fps"] = "240.000000";
  {
    MediaWriter w(path, cfg);
    std::vector<float> audio(kRate / 30, 0.0f);
    for (int i = 0; i < 48; ++i) {
      w.write_frame(cv::Mat(48, 64, CV_8UC3, cv::Scalar::all(i * 5)));
      w.write_audio(audio.data(), audio.size());
    }
    w.finish();
  }
  MediaReader reader(path);
  EXPECT_DOUBLE_EQ(reader.info().time_mapping.capture_fps, 240.0);
  EXPECT_DOUBLE_EQ(reader.info().time_mapping.video_scale, 30.0 / 240.0);
  EXPECT_NE(reader.info().time_mapping.description.find("slow motion"), std::string::npos);
  const auto frames = reader.read_video();
  ASSERT_EQ(frames.size(), 48u);
  for (size_t i = 0; i < frames.size(); ++i) EXPECT_NEAR(frames[i].t_s, i / 240.0, 1e-5);
  // The audio was stretched with the video, so it is mapped the same way.
  EXPECT_DOUBLE_EQ(reader.info().time_mapping.audio_scale, 30.0 / 240.0);
  EXPECT_NEAR(reader.read_audio(kRate).duration_s(), 48 / 240.0, 0.01);

  MediaReaderOptions raw;
  raw.map_capture_rate = false;
  EXPECT_NEAR(MediaReader(path, raw).read_video().back().t_s, 47 / 30.0, 1e-5);
}

// Seen reviewing what the reader makes of the tag while writing
// tests/fuzz/fuzz_media.cc: "nan" passed every comparison and made every time
// NaN, "inf" and 1e300 scaled them all to zero. Such a tag is ignored.
TEST(Media, CaptureRateTagThatIsNotAFrameRateIsIgnored) {
  TempDir dir;
  for (const char* tag : {"nan", "inf", "1e300", "-240"}) {
    const auto path = dir / (std::string("tag_") + tag + ".mp4");
    MediaWriterConfig cfg;
    cfg.width = 32;
    cfg.height = 16;
    cfg.frame_rate = {30, 1};
    cfg.preset = "ultrafast";
    cfg.audio_codec = AudioCodec::kNone;
    cfg.metadata["com.android.capture.fps"] = tag;
    {
      MediaWriter w(path, cfg);
      for (int i = 0; i < 6; ++i) w.write_frame(cv::Mat(16, 32, CV_8UC3, cv::Scalar::all(i * 20)));
      w.finish();
    }
    MediaReader reader(path);
    const TimeMapping& m = reader.info().time_mapping;
    EXPECT_EQ(m.capture_fps, 0.0) << tag;
    EXPECT_EQ(m.video_scale, 1.0) << tag;
    const auto frames = reader.read_video();
    ASSERT_EQ(frames.size(), 6u) << tag;
    for (size_t i = 0; i < frames.size(); ++i) EXPECT_NEAR(frames[i].t_s, i / 30.0, 1e-6) << tag;
  }
}

// A 32×16, 30 fps clip without audio whose frame i has colour `colour(i)`,
// and its bytes, for the tests that damage one box of it.
std::string write_silent_clip(const std::filesystem::path& path, int frames,
                              const std::function<cv::Scalar(int)>& colour) {
  MediaWriterConfig cfg;
  cfg.width = 32;
  cfg.height = 16;
  cfg.frame_rate = {30, 1};
  cfg.audio_codec = AudioCodec::kNone;
  {
    MediaWriter w(path, cfg);
    for (int i = 0; i < frames; ++i) w.write_frame(cv::Mat(16, 32, CV_8UC3, colour(i)));
    w.finish();
  }
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

// Found by fuzz_media: a 24-byte ctts box declaring 150 994 945 entries made
// FFmpeg's demuxer allocate 1.2 GB before reading one (libFuzzer's
// out-of-memory); FFmpeg's allocations are now capped and the file refused.
TEST(Media, SampleTableLargerThanTheFileIsAnInputError) {
  TempDir dir;
  const auto path = dir / "ctts.mp4";
  std::string bytes =
      write_silent_clip(path, 12, [](int i) { return cv::Scalar(i * 20, 0, 255 - i * 20); });
  EXPECT_NO_THROW(MediaReader{path});
  const size_t ctts = bytes.find("ctts");
  ASSERT_NE(ctts, std::string::npos) << "the writer's clip has no ctts box (no B-frames?)";
  const char count[4] = {0x09, 0x00, 0x00, 0x01};  // entries, big-endian, after version and flags
  bytes.replace(ctts + 8, 4, count, 4);
  std::ofstream(path, std::ios::binary | std::ios::trunc) << bytes;
  try {
    MediaReader reader(path);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kInput);
    EXPECT_NE(std::string(e.what()).find("ctts.mp4: damaged header"), std::string::npos)
        << e.what();
  }
}

// Found by fuzz_media: an stts entry of 4 127 195 142 samples of delta
// 0xfc000c80 made FFmpeg report a stream duration of -1.0e13 s, passed on as
// is. A negative duration is unknown (0), never negative.
TEST(Media, NegativeStreamDurationIsReadAsUnknown) {
  TempDir dir;
  const auto path = dir / "stts.mp4";
  std::string bytes = write_silent_clip(path, 6, [](int i) { return cv::Scalar::all(i * 40); });
  const size_t stts = bytes.find("stts");
  ASSERT_NE(stts, std::string::npos);
  const char entry[8] = {'\xf6', 0, 0, 6, '\xfc', 0, '\x0c', '\x80'};  // count, delta (big-endian)
  bytes.replace(stts + 12, 8, entry, 8);
  std::ofstream(path, std::ios::binary | std::ios::trunc) << bytes;
  try {
    MediaReader reader(path);
    const MediaInfo& info = reader.info();
    EXPECT_GE(info.video->duration_s, 0.0);
    EXPECT_TRUE(std::isfinite(info.video->duration_s));
    EXPECT_GE(info.duration_s, 0.0);
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kInput) << e.what();  // refusing the file is fine too
  }
}

// What FFmpeg passes on from header fields a damaged or odd file sets (the
// reliability issue's list): a display matrix that is not a quarter turn, a
// media time scale of zero, an edit list pointing past the stream, an audio
// sample rate of zero. Each clip is made by the ffmpeg command line and one
// field patched; the reader must refuse the file by name or give a size,
// rotation, times and audio that are usable.
TEST(Media, HeaderFieldsFfmpegPassesOnAreReadSafely) {
  TempDir dir;
  const std::string video = (dir / "v.mp4").string(), audio = (dir / "a.mov").string();
  ASSERT_EQ(std::system(("ffmpeg -nostdin -v error -f lavfi -i testsrc=size=32x16:rate=30 -t 0.5 "
                         "-c:v libx264 -y " +
                         video)
                            .c_str()),
            0);
  ASSERT_EQ(std::system(("ffmpeg -nostdin -v error -f lavfi -i testsrc=size=32x16:rate=30 -f lavfi "
                         "-i sine=frequency=440:sample_rate=48000 -t 0.5 -c:v libx264 -c:a "
                         "pcm_s16le -shortest -y " +
                         audio)
                            .c_str()),
            0);
  auto bytes_of = [](const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
  };
  // Writes `source` with big-endian words replaced: each patch gives a box
  // type, which of its boxes (0: the first), the offset after the type and
  // the words.
  struct Patch {
    std::string box;
    int nth;
    size_t offset;
    std::vector<uint32_t> words;
  };
  auto patched = [&](const std::string& source, const std::vector<Patch>& patches,
                     const std::string& name) {
    std::string b = bytes_of(source);
    for (const Patch& p : patches) {
      size_t at = b.find(p.box);
      for (int k = 0; k < p.nth && at != std::string::npos; ++k) at = b.find(p.box, at + 1);
      EXPECT_NE(at, std::string::npos) << p.box;
      if (at == std::string::npos) continue;
      for (size_t k = 0; k < p.words.size(); ++k)
        for (int byte = 0; byte < 4; ++byte)
          b[at + p.offset + 4 * k + static_cast<size_t>(byte)] =
              static_cast<char>((p.words[k] >> (24 - 8 * byte)) & 0xff);
    }
    const auto out = dir / name;
    std::ofstream(out, std::ios::binary) << b;
    return out;
  };
  const uint32_t c45 = 46341, minus_c45 = static_cast<uint32_t>(-46341);  // cos 45° in 16.16
  struct Case {
    std::filesystem::path file;
    bool has_audio;
    std::string refused_for;  // the reason expected, or "" when either answer is fine
  };
  // FFmpeg takes a zero sample rate from the track's time scale, so both go.
  const std::vector<Case> cases = {
      {patched(video, {{"tkhd", 0, 44, {c45, c45, 0, minus_c45, c45}}}, "rotated45.mp4"), false,
       ""},
      // FFmpeg reads the time scale as 1: 15 frames 512 s apart, of which one
      // was decoded before the reader refused the rate.
      {patched(video, {{"mdhd", 0, 16, {0}}}, "timescale0.mp4"), false, "below 1 fps"},
      {patched(video, {{"elst", 0, 16, {0x7fffff00}}}, "edit_past.mp4"), false, ""},
      {patched(audio, {{"sowt", 0, 28, {0}}, {"mdhd", 1, 16, {0}}}, "rate0.mov"), true, ""},
  };
  for (const Case& c : cases) {
    const std::string name = c.file.filename().string();
    try {
      MediaReader reader(c.file);
      const MediaInfo& info = reader.info();
      EXPECT_TRUE(c.refused_for.empty()) << name << " was read";
      ASSERT_TRUE(info.video) << name;
      const int rot = info.video->rotation_deg;
      EXPECT_TRUE(rot == 0 || rot == 90 || rot == 180 || rot == 270) << name << ": " << rot;
      EXPECT_GT(info.video->width, 0) << name;
      EXPECT_TRUE(std::isfinite(info.duration_s) && info.duration_s >= 0) << name;
      EXPECT_TRUE(std::isfinite(info.time_mapping.video_scale) && info.time_mapping.video_scale > 0)
          << name;
      for (const VideoFrame& f : reader.read_video()) {
        EXPECT_TRUE(std::isfinite(f.t_s)) << name;
        EXPECT_EQ(f.bgr.cols, info.video->width) << name;
        EXPECT_EQ(f.bgr.rows, info.video->height) << name;
      }
      if (info.audio) {
        EXPECT_GT(info.audio->sample_rate_hz, 0) << name;
        const AudioTrack a = reader.read_audio(8000);
        for (float x : a.samples) ASSERT_TRUE(std::isfinite(x)) << name;
      } else if (c.has_audio) {
        EXPECT_THROW(reader.read_audio(), Error) << name;  // a clear "no audio stream"
      }
    } catch (const Error& e) {
      EXPECT_EQ(e.kind(), ErrorKind::kInput) << name << ": " << e.what();
      EXPECT_NE(std::string(e.what()).find(name), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(c.refused_for), std::string::npos) << e.what();
    }
  }
}

TEST(Media, ReadsClipsMadeByTheFfmpegCommandLine) {
  if (!fbd::testing::have_program("ffmpeg")) GTEST_SKIP() << "ffmpeg CLI not installed";
  TempDir dir;
  // 44.1 kHz PCM with a one-sample click at exactly 0.5 s, rotated 90° by metadata,
  // tagged as an Android slow-motion file whose timeline is already real time.
  const auto encoded = dir / "cli_encoded.mov";
  const auto path = dir / "cli.mov";
  const std::string encode =
      "ffmpeg -nostdin -y -f lavfi -i testsrc=size=96x64:rate=240:duration=1 -f lavfi -i "
      "\"aevalsrc='if(eq(n\\,22050)\\,0.9\\,0)':s=44100:d=1\" -c:v libx264 -preset ultrafast "
      "-c:a pcm_s16le " +
      encoded.string();
  ASSERT_EQ(fbd::testing::run_quiet(encode), 0);
  // FFmpeg 5.1 writes a rotation only when stream-copying.
  const std::string tag = "ffmpeg -nostdin -y -i " + encoded.string() +
                          " -c copy -metadata:s:v:0 rotate=90 -metadata com.android.capture.fps=240"
                          " -movflags use_metadata_tags " +
                          path.string();
  ASSERT_EQ(fbd::testing::run_quiet(tag), 0);
  MediaReader reader(path);
  ASSERT_TRUE(reader.info().video);
  EXPECT_TRUE(reader.info().video->rotation_deg == 90 || reader.info().video->rotation_deg == 270);
  EXPECT_EQ(reader.info().video->width, 64);
  EXPECT_EQ(reader.info().video->height, 96);
  EXPECT_DOUBLE_EQ(reader.info().time_mapping.video_scale, 1.0);
  EXPECT_DOUBLE_EQ(reader.info().time_mapping.capture_fps, 240.0);
  const auto frames = reader.read_video(0.0, 0.05);
  ASSERT_FALSE(frames.empty());
  ASSERT_EQ(frames[0].bgr.cols, 64);
  ASSERT_EQ(frames[0].bgr.rows, 96);
  // Our upright frame must match FFmpeg's own auto-rotated decode of the same frame.
  const auto png = dir / "first.png";
  ASSERT_EQ(fbd::testing::run_quiet("ffmpeg -nostdin -y -i " + path.string() + " -frames:v 1 " +
                                    png.string()),
            0);
  const cv::Mat reference = cv::imread(png.string());
  ASSERT_EQ(reference.size(), frames[0].bgr.size());
  EXPECT_LT(cv::mean(cv::abs(reference - frames[0].bgr))[0] +
                cv::mean(cv::abs(frames[0].bgr - reference))[0],
            8.0);
  const AudioTrack audio = reader.read_audio(kRate);
  const auto peak = std::max_element(audio.samples.begin(), audio.samples.end(),
                                     [](float a, float b) { return std::abs(a) < std::abs(b); });
  const double t_peak = audio.time_of_sample_s(peak - audio.samples.begin());
  EXPECT_NEAR(t_peak, 0.5, 1.0 / kRate) << "resampling 44.1→48 kHz shifted the click";
}

// The decoder tells which pictures the encoder predicted from both sides
// (B-frames of a stream that reorders), as ffprobe lists them; a stream
// coded without B-frames has none.
TEST(Media, MarksTheFramesPredictedFromBothSides) {
  ASSERT_TRUE(fbd::testing::have_program("ffprobe")) << "scripts/install-deps.sh installs ffmpeg";
  TempDir dir;
  for (const std::string bframes : {"", "-bf 0 "}) {
    const auto path = dir / (bframes.empty() ? "b.mp4" : "p.mp4");
    const auto types = dir / "types.txt";
    ASSERT_EQ(fbd::testing::run_quiet(
                  "ffmpeg -nostdin -y -f lavfi -i testsrc=size=96x64:rate=240:duration=0.3 "
                  "-c:v libx264 -preset veryfast " +
                  bframes + "-pix_fmt yuv420p " + path.string()),
              0);
    ASSERT_EQ(fbd::testing::run_quiet("ffprobe -v error -select_streams v:0 -show_entries "
                                      "frame=pict_type -of csv=p=0 -o " +
                                      types.string() + " " + path.string()),
              0);
    std::ifstream in(types);
    std::string listed;
    for (std::string line; std::getline(in, line);)
      if (!line.empty()) listed += line[0];
    const auto frames = MediaReader(path).read_video();
    ASSERT_EQ(frames.size(), listed.size()) << bframes;
    std::string read;
    for (const auto& f : frames) read += f.bidirectional ? 'B' : '-';
    std::string expected = listed;
    for (char& c : expected) c = c == 'B' ? 'B' : '-';
    EXPECT_EQ(read, expected) << bframes;
    const auto n_b = std::count(read.begin(), read.end(), 'B');
    if (bframes.empty())
      EXPECT_GT(n_b, static_cast<long>(frames.size() / 2)) << read;
    else
      EXPECT_EQ(n_b, 0) << read;
  }
}

TEST(Media, BadFilesGiveClearErrorsNamingTheFile) {
  TempDir dir;
  auto expect_error = [](const std::filesystem::path& p, const std::string& reason_part) {
    try {
      MediaReader r(p);
      r.read_video();
      FAIL() << "no error for " << p;
    } catch (const Error& e) {
      EXPECT_EQ(e.kind(), ErrorKind::kInput);
      EXPECT_NE(std::string(e.what()).find(p.string()), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(reason_part), std::string::npos) << e.what();
    }
  };
  expect_error(dir / "missing.mov", "no such file");
  std::ofstream(dir / "empty.mov").close();
  expect_error(dir / "empty.mov", "empty");
  {
    std::ofstream junk(dir / "junk.mov", std::ios::binary);
    for (int i = 0; i < 5000; ++i) junk.put(static_cast<char>((i * 7919) & 0xff));
  }
  expect_error(dir / "junk.mov", "not a readable media file");
  const auto good = dir / "good.mov";
  write_flash_clip(good, AudioCodec::kAac);
  const auto size = std::filesystem::file_size(good);
  std::filesystem::copy_file(good, dir / "truncated.mov");
  std::filesystem::resize_file(dir / "truncated.mov", size / 2);
  expect_error(dir / "truncated.mov", "truncated or corrupt");
  // Two streams of other sizes spliced into one (MPEG-TS carries each part's
  // header in band): the header says the first size, later frames decode at
  // the second. Refused, not passed on as frames of two sizes.
  const auto part = [&](const std::string& size, double offset_s, const std::string& name) {
    return fbd::testing::run_quiet(
        "ffmpeg -nostdin -y -f lavfi -i testsrc=size=" + size +
        ":rate=30 -t 0.3 -c:v libx264 -pix_fmt yuv420p -output_ts_offset " +
        std::to_string(offset_s) + " " + (dir / name).string());
  };
  ASSERT_EQ(part("32x16", 0.0, "a.ts"), 0);
  ASSERT_EQ(part("48x32", 0.3, "b.ts"), 0);
  {
    std::ofstream spliced(dir / "spliced.ts", std::ios::binary);
    for (const char* name : {"a.ts", "b.ts"}) {
      std::ifstream in(dir / name, std::ios::binary);
      spliced << in.rdbuf();
    }
  }
  expect_error(dir / "spliced.ts", "decodes at 48x32, but the stream is 32x16");
}

}  // namespace
}  // namespace fbd::io
