// Flash events: a luminance step seen in the video and its bang heard
// seconds later. The clips are made here: a dim, noisy scene that flashes
// once, and audio of wind with slow gusts, voices, and a low rumble 11 s
// after the flash at the modest level a bang kilometres away has.
#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>
#include <random>

#include "../support/temp_dir.h"
#include "fbd/audio/bang_search.h"
#include "fbd/audio/lowpass.h"
#include "fbd/core/acoustics.h"
#include "fbd/core/atomic_file.h"
#include "fbd/core/error.h"
#include "fbd/core/log.h"
#include "fbd/infer/measure.h"
#include "fbd/io/media_writer.h"
#include "fbd/vision/flash_event.h"

namespace fbd::infer {
namespace {

constexpr int kRate = 48000;

std::vector<float> noise(size_t n, std::mt19937& rng) {
  std::normal_distribution<float> g(0.f, 1.f);
  std::vector<float> x(n);
  for (float& v : x) v = g(rng);
  return x;
}

// Wind: low-frequency noise whose level drifts by up to ±60 % over seconds.
std::vector<float> wind(double duration_s, double rms, std::mt19937& rng) {
  const size_t n = static_cast<size_t>(duration_s * kRate);
  std::vector<float> x = audio::lowpass_butterworth(noise(n, rng), kRate, 150, 4);
  double p = 0;
  for (float v : x) p += static_cast<double>(v) * v;
  const double scale = rms / std::sqrt(p / n);
  std::uniform_real_distribution<double> phase(0, 2 * M_PI);
  const double p1 = phase(rng), p2 = phase(rng);
  for (size_t i = 0; i < n; ++i) {
    const double t = static_cast<double>(i) / kRate;
    const double gust =
        1 + 0.4 * std::sin(2 * M_PI * 0.31 * t + p1) + 0.2 * std::sin(2 * M_PI * 0.9 * t + p2);
    x[i] = static_cast<float>(x[i] * scale * gust);
  }
  // The microphone's own hiss, 60 dB below full scale.
  const std::vector<float> hiss = noise(n, rng);
  for (size_t i = 0; i < n; ++i) x[i] += 0.001f * hiss[i];
  return x;
}

// A voice-like burst: harmonics of a gliding pitch from 200 Hz to 3 kHz,
// falling 6 dB per octave, under a smooth envelope.
void add_voice(std::vector<float>& x, double t0_s, double duration_s, double f0_hz, double rms) {
  const size_t i0 = static_cast<size_t>(t0_s * kRate), n = static_cast<size_t>(duration_s * kRate);
  double phase = 0;
  for (size_t k = 0; k < n && i0 + k < x.size(); ++k) {
    const double t = static_cast<double>(k) / kRate;
    const double f = f0_hz * (1 + 0.04 * std::sin(2 * M_PI * 2 * t));  // intonation
    phase += 2 * M_PI * f / kRate;
    double s = 0;
    for (int h = 1; h * f0_hz <= 3000; ++h)
      if (h * f0_hz >= 200) s += std::sin(h * phase) / h;
    const double env = std::sin(M_PI * t / duration_s);
    x[i0 + k] += static_cast<float>(rms * 1.6 * env * env * s);
  }
}

// A distant bang: noise below 250 Hz (the air has taken the rest) that
// rises in 5 ms and decays over about a second.
void add_bang(std::vector<float>& x, double t_s, double rms, std::mt19937& rng) {
  const size_t i0 = static_cast<size_t>(std::lround(t_s * kRate)),
               n = static_cast<size_t>(1.5 * kRate);
  std::vector<float> b = audio::lowpass_butterworth(noise(n + kRate / 10, rng), kRate, 250, 4);
  b.erase(b.begin(), b.begin() + kRate / 10);  // past the filter's start
  double p = 0;
  for (float v : b) p += static_cast<double>(v) * v;
  const double scale = rms / std::sqrt(p / n);
  for (size_t k = 0; k < n && i0 + k < x.size(); ++k) {
    const double t = static_cast<double>(k) / kRate;
    const double env = std::min(1.0, t / 0.005) * std::exp(-t / 0.3);
    x[i0 + k] += static_cast<float>(scale * env * b[k]);
  }
}

// A dim scene with fixed texture; each frame adds sensor noise and, from
// t_flash_s on, a flash in `region` that decays in 0.15 s.
class Scene {
 public:
  Scene(int width, int height, std::mt19937& rng) : rng_(rng()), base_(height, width, CV_32FC1) {
    rng_.fill(base_, cv::RNG::UNIFORM, 15, 45);
    cv::GaussianBlur(base_, base_, cv::Size(0, 0), 3);
  }
  cv::Mat frame(double t_s, double t_flash_s, const cv::Rect& region, double flash_levels) {
    cv::Mat f = base_.clone();
    cv::Mat n(f.size(), CV_32FC1);
    rng_.fill(n, cv::RNG::NORMAL, 0, 3);
    f += n;
    if (t_s >= t_flash_s) {
      cv::Mat lit = f(region);
      lit += flash_levels * std::exp(-(t_s - t_flash_s) / 0.15);
    }
    cv::Mat grey, bgr;
    f.convertTo(grey, CV_8UC1);
    cv::cvtColor(grey, bgr, cv::COLOR_GRAY2BGR);
    return bgr;
  }

 private:
  cv::RNG rng_;
  cv::Mat base_;
};

TEST(FlashVision, NoFlashInAStillNoisyScene) {
  std::mt19937 rng(3);
  Scene scene(320, 180, rng);
  vision::FlashDetector detector;
  for (int k = 0; k < 300; ++k)
    detector.add_frame(scene.frame(k / 30.0, 1e9, cv::Rect(), 0), k / 30.0);
  const vision::FlashResult r = detector.detect();
  EXPECT_FALSE(r.found());
  EXPECT_NE(r.reason.find("no luminance step"), std::string::npos) << r.reason;
}

TEST(FlashVision, ALightSwitchedOnIsNotAFlash) {
  std::mt19937 rng(4);
  Scene scene(320, 180, rng);
  vision::FlashDetector detector;
  const cv::Rect lamp(40, 60, 60, 50);
  for (int k = 0; k < 300; ++k) {
    cv::Mat f = scene.frame(k / 30.0, 1e9, cv::Rect(), 0);
    if (k >= 120) {
      cv::Mat lit = f(lamp);
      lit += cv::Scalar::all(60);  // and stays on
    }
    detector.add_frame(f, k / 30.0);
  }
  const vision::FlashResult r = detector.detect();
  EXPECT_FALSE(r.found());
  EXPECT_NE(r.reason.find("stayed up"), std::string::npos) << r.reason;
}

TEST(FlashVision, FindsAFlashInPartOfTheFrameWithItsRegion) {
  std::mt19937 rng(5);
  Scene scene(320, 180, rng);
  vision::FlashDetector detector;
  const cv::Rect burst(210, 25, 70, 45);  // a firework: a sixth of the frame's width
  const double t_flash_s = 2.013;
  for (int k = 0; k < 180; ++k)
    detector.add_frame(scene.frame(k / 30.0, t_flash_s, burst, 40), k / 30.0);
  const vision::FlashResult r = detector.detect();
  ASSERT_EQ(r.flashes.size(), 1u) << r.reason;
  const vision::Flash& f = r.flashes[0];
  EXPECT_LE(f.t_last_dark_s, t_flash_s);
  EXPECT_GE(f.t_first_bright_s, t_flash_s);
  EXPECT_NEAR(f.t_flash_s, t_flash_s, 1 / 60.0 + 1e-9);
  EXPECT_NEAR(f.uncertainty_s, 1 / 30.0 / std::sqrt(12.0), 1e-6);
  // The box holds the burst and not much more than the cells it touches.
  EXPECT_EQ((f.box & burst).area(), burst.area()) << f.box;
  EXPECT_LT(f.box.area(), 4 * burst.area()) << f.box;
  EXPECT_GT(f.snr, 12);
}

TEST(BangSearch, NoBangInPureWind) {
  std::mt19937 rng(6);
  io::AudioTrack track;
  track.sample_rate_hz = kRate;
  track.samples = wind(20, 0.03, rng);
  const audio::BangResult r = audio::search_bang(track, 2, 18);
  EXPECT_FALSE(r.bang) << r.bang->t_bang_s;
  EXPECT_NE(r.reason.find("no rise"), std::string::npos) << r.reason;
}

TEST(BangSearch, FindsABangAmongVoicesWithinAFewMilliseconds) {
  for (unsigned seed : {7u, 8u, 9u, 10u, 11u, 12u}) {
    std::mt19937 rng(seed);
    io::AudioTrack track;
    track.sample_rate_hz = kRate;
    track.samples = wind(20, 0.03, rng);
    // Louder than the bang, and some inside its span: rejected as voices.
    add_voice(track.samples, 3.1, 0.7, 140, 0.12);
    add_voice(track.samples, 6.4, 0.5, 210, 0.10);
    add_voice(track.samples, 12.2, 0.9, 120, 0.15);
    const double t_bang_s = 9.3071;
    add_bang(track.samples, t_bang_s, 0.2, rng);
    const audio::BangResult r = audio::search_bang(track, 2, 18);
    ASSERT_TRUE(r.bang) << r.reason;
    EXPECT_NEAR(r.bang->t_bang_s, t_bang_s, 0.005) << "seed " << seed;
    std::printf("seed %u: bang %+.2f ms, ±%.2f ms, %.1f dB\n", seed,
                (r.bang->t_bang_s - t_bang_s) * 1e3, r.bang->uncertainty_s * 1e3, r.bang->snr_db);
    EXPECT_GE(r.voice_like, 1) << "seed " << seed;
    EXPECT_GT(r.bang->uncertainty_s, 0);
    EXPECT_LT(r.bang->uncertainty_s, 0.01);
  }
}

// The clip: 320×180 at 30 fps, 14 s; the whole frame flashes at 1.513 s,
// the bang arrives 11 s later (3.8 km at 20 °C).
void make_flash_clip(const std::filesystem::path& path, double t_flash_s, double delay_s) {
  std::mt19937 rng(11);
  const double duration_s = 14;
  io::MediaWriterConfig w;
  w.width = 320, w.height = 180;
  w.frame_rate = {30, 1};
  w.audio_codec = io::AudioCodec::kAac;
  io::MediaWriter writer(path, w);
  Scene scene(w.width, w.height, rng);
  for (int k = 0; k < duration_s * 30; ++k)
    writer.write_frame(scene.frame(k / 30.0, t_flash_s, cv::Rect(0, 0, w.width, w.height), 35));
  std::vector<float> a = wind(duration_s, 0.03, rng);
  add_voice(a, 4.0, 0.8, 150, 0.12);
  add_voice(a, 9.5, 0.6, 200, 0.10);
  add_voice(a, 12.9, 0.7, 130, 0.12);
  add_bang(a, t_flash_s + delay_s, 0.2, rng);
  writer.write_audio(a.data(), a.size());
  writer.finish();
}

class FlashClip : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    log::set_level(log::Level::kError);
    tmp_ = new fbd::testing::TempDir();
    make_flash_clip(*tmp_ / "flash.mov", kFlash_s, kDelay_s);
  }
  static void TearDownTestSuite() { delete tmp_; }
  static Measurement run(const std::string& event) {
    MeasureConfig c;
    c.clip = *tmp_ / "flash.mov";
    c.event = event;
    c.json = *tmp_ / (event + ".json");
    Measurement m = measure(c, false);
    write_measurement_json(c.json, m);
    return m;
  }
  static constexpr double kFlash_s = 1.513, kDelay_s = 11.0;
  static fbd::testing::TempDir* tmp_;
};
fbd::testing::TempDir* FlashClip::tmp_ = nullptr;

void expect_flash_distance(const Measurement& m) {
  ASSERT_EQ(m.events.size(), 1u) << (m.notes.empty() ? "" : m.notes.back());
  const MeasuredEvent& e = m.events[0];
  const double truth_m = speed_of_sound_mps(20) * 11.0;
  EXPECT_EQ(e.event, "flash");
  EXPECT_EQ(e.method, "physics");
  ASSERT_TRUE(e.depth_m && e.t_video_s && e.t_audio_s);
  EXPECT_NEAR(*e.depth_m, truth_m, 0.02 * truth_m);
  EXPECT_NEAR(*e.t_video_s, 1.513, 1 / 60.0 + 1e-9);
  EXPECT_GT(e.uncertainty_m, 0);
  EXPECT_LT(e.uncertainty_m, 0.02 * truth_m);
  EXPECT_EQ(e.box[2], 320);  // the whole frame flashed
  std::printf("flash clip: depth %.1f m (truth %.1f m, error %.2f %%), ±%.1f m, %s\n", *e.depth_m,
              truth_m, 100 * (*e.depth_m - truth_m) / truth_m, e.uncertainty_m, e.quality.c_str());
}

TEST_F(FlashClip, FlashEventGivesItsDistanceWithinTwoPercent) {
  const Measurement m = run("flash");
  expect_flash_distance(m);
  EXPECT_EQ(m.flashes, 1);
  const auto j = nlohmann::json::parse(read_text_file(*tmp_ / "flash.json"));
  EXPECT_EQ(j["events"][0]["event"], "flash");
  EXPECT_EQ(j["flashes"], 1);
}

TEST_F(FlashClip, AutoFallsBackToTheFlashWithNoMovingObject) {
  const Measurement m = run("auto");
  expect_flash_distance(m);
  bool said = false;
  for (const std::string& n : m.notes)
    said = said || n.find("flash events were searched") != std::string::npos;
  EXPECT_TRUE(said);
}

TEST_F(FlashClip, RefusesAnUnknownEventAndALearnedFlash) {
  MeasureConfig c;
  c.clip = *tmp_ / "flash.mov";
  c.event = "lightning";
  try {
    measure(c, false);
    ADD_FAILURE() << "accepted --event lightning";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("--event"), std::string::npos) << e.what();
  }
  c.event = "flash";
  c.method = "learned";
  EXPECT_THROW(measure(c, false), Error);
}

TEST_F(FlashClip, ImpactOnlyFindsNoDepth) {
  const Measurement m = run("impact");
  for (const MeasuredEvent& e : m.events) EXPECT_NE(e.event, "flash");
  EXPECT_EQ(m.flashes, 0);
}

}  // namespace
}  // namespace fbd::infer
