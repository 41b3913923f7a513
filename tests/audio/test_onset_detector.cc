// Onset detection on synthetic signals whose onsets are known by construction.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "fbd/audio/onset_detector.h"
#include "fbd/core/error.h"
#include "signals.h"

namespace fbd::audio {
namespace {

using namespace fbd::audio::testing;

constexpr double kNoiseRms = 1e-3;  // -60 dBFS background

class ClickInNoise : public ::testing::TestWithParam<double> {};

TEST_P(ClickInNoise, OneOnsetWithinAMillisecondAtKnownSnr) {
  const double snr_db = GetParam();
  std::vector<float> x = white_noise(kRateHz, kNoiseRms, 11);
  const size_t at = 30017;  // not on the 1 ms hop grid
  add_click(x, at, kNoiseRms * kNoiseRms * db_to_power(snr_db), 0.004, 12);
  const io::AudioTrack track = make_track(x, 3.25);
  const auto onsets = detect_impact_onsets(track);
  ASSERT_EQ(onsets.size(), 1u) << "snr " << snr_db;
  const double truth_s = track.time_of_sample_s(at);
  const double error_ms = 1e3 * (onsets[0].t_onset_s - truth_s);
  EXPECT_GE(error_ms, -0.3);
  EXPECT_LE(error_ms, 1.0);
  EXPECT_GE(onsets[0].t_peak_s, onsets[0].t_onset_s);
  EXPECT_EQ(onsets[0].onset_sample, track.sample_at(onsets[0].t_onset_s));
  // Strength is the click's level over the floor, within the spread of 2 ms windows.
  EXPECT_NEAR(onsets[0].strength_db, snr_db, 3.0);
  EXPECT_NEAR(onsets[0].floor_dbfs, -60.0, 1.5);
  EXPECT_FALSE(onsets[0].clipped);
}

INSTANTIATE_TEST_SUITE_P(Snr, ClickInNoise, ::testing::Values(15.0, 20.0, 30.0, 50.0));

TEST(OnsetDetector, ConfidenceGrowsWithSnr) {
  double last = 0;
  for (double snr_db : {14.0, 20.0, 30.0}) {
    std::vector<float> x = white_noise(kRateHz / 2, kNoiseRms, 5);
    add_click(x, 12000, kNoiseRms * kNoiseRms * db_to_power(snr_db), 0.004, 6);
    const auto onsets = detect_impact_onsets(make_track(x));
    ASSERT_EQ(onsets.size(), 1u);
    EXPECT_GT(onsets[0].confidence, last) << snr_db;
    last = onsets[0].confidence;
  }
  EXPECT_GT(last, 0.8);
}

TEST(OnsetDetector, SoftRaisedCosineOnsetOnAToneFoundWithinTwoMs) {
  for (double peak : {0.01, 0.1}) {  // ~27 and ~47 dB over the noise
    SCOPED_TRACE(peak);
    std::vector<float> x = white_noise(kRateHz, kNoiseRms, 21);
    const size_t at = 24011;
    const double ramp_s = 0.005;
    for (size_t i = at; i < x.size(); ++i) {
      const double t = static_cast<double>(i - at) / kRateHz;
      const double gain = t < ramp_s ? 0.5 * (1.0 - std::cos(M_PI * t / ramp_s)) : 1.0;
      x[i] += static_cast<float>(peak * gain * std::exp(-t / 0.05) * std::sin(2 * M_PI * 1500 * t));
    }
    const auto onsets = detect_impact_onsets(make_track(x));
    ASSERT_EQ(onsets.size(), 1u);
    const double error_ms = 1e3 * (onsets[0].t_onset_s - static_cast<double>(at) / kRateHz);
    EXPECT_GE(error_ms, -0.3);
    EXPECT_LE(error_ms, 2.0);
    // A 5 ms build-up is less impact-like than a click of the same level.
    std::vector<float> y = white_noise(kRateHz, kNoiseRms, 21);
    add_click(y, at, peak * peak / 2, 0.05, 22);
    const auto clicks = detect_impact_onsets(make_track(y));
    ASSERT_EQ(clicks.size(), 1u);
    EXPECT_LT(onsets[0].confidence, clicks[0].confidence);
  }
}

TEST(OnsetDetector, TwoImpactsThirtyMsApartAreBothFound) {
  std::vector<float> x = white_noise(kRateHz, kNoiseRms, 31);
  const size_t first = 20000, second = first + static_cast<size_t>(0.030 * kRateHz);
  add_click(x, first, 1e-6 * db_to_power(30), 0.004, 32);
  add_click(x, second, 1e-6 * db_to_power(25), 0.004, 33);
  const auto onsets = detect_impact_onsets(make_track(x));
  ASSERT_EQ(onsets.size(), 2u);
  EXPECT_NEAR(onsets[0].t_onset_s, static_cast<double>(first) / kRateHz, 1e-3);
  EXPECT_NEAR(onsets[1].t_onset_s, static_cast<double>(second) / kRateHz, 1e-3);
  EXPECT_GT(onsets[0].strength_db, onsets[1].strength_db);
  // Closer than min_separation_s, only the stronger stays.
  OnsetOptions merge;
  merge.min_separation_s = 0.040;
  const auto merged = detect_impact_onsets(make_track(x), merge);
  ASSERT_EQ(merged.size(), 1u);
  EXPECT_NEAR(merged[0].t_onset_s, static_cast<double>(first) / kRateHz, 1e-3);
}

// Adds white noise from sample `at` whose level climbs steadily, in dB, from
// `from_db` to `to_db` over the noise power `noise_power` in `ramp_s`, then
// decays with a 10 ms time constant: a rise no 10 ms median falls behind by
// 10 dB, as a soft body's thump builds up over its contact.
void add_climb(std::vector<float>& x, size_t at, double noise_power, double from_db, double to_db,
               double ramp_s, uint64_t seed) {
  const std::vector<float> burst = white_noise(static_cast<size_t>(0.1 * kRateHz), 1.0, seed);
  for (size_t i = 0; i < burst.size() && at + i < x.size(); ++i) {
    const double t = static_cast<double>(i) / kRateHz;
    const double db = t < ramp_s ? from_db + (to_db - from_db) * t / ramp_s : to_db;
    const double decay = t < ramp_s ? 1.0 : std::exp(-(t - ramp_s) / 0.01);
    x[at + i] += static_cast<float>(std::sqrt(noise_power * db_to_power(db)) * decay * burst[i]);
  }
}

TEST(OnsetDetector, ASoundClimbingOutOfTheQuietIsFoundHoweverSlowly) {
  std::vector<float> x = white_noise(kRateHz, kNoiseRms, 71);
  const size_t at = 24007;
  const double ramp_s = 0.02;  // 1 dB per ms up to 20 dB over the noise
  add_climb(x, at, kNoiseRms * kNoiseRms, -3.0, 20.0, ramp_s, 72);
  OnsetOptions sudden_only;
  sudden_only.climb_db = 0;
  sudden_only.band_onsets = false;  // the whole band's rule alone
  EXPECT_TRUE(detect_impact_onsets(make_track(x), sudden_only).empty())
      << "no 2 ms window stands 10 dB above the 10 ms before it";
  const auto onsets = detect_impact_onsets(make_track(x));
  ASSERT_EQ(onsets.size(), 1u);
  const double after_ms = 1e3 * (onsets[0].t_onset_s - static_cast<double>(at) / kRateHz);
  EXPECT_GE(after_ms, 0.0);
  EXPECT_LE(after_ms, 1e3 * ramp_s);
  EXPECT_GT(onsets[0].strength_db, 15.0);
}

TEST(OnsetDetector, AClimbInsideALouderSoundNeedsASuddenRise) {
  // A steady sound 25 dB over the noise from 0.3 s to 0.6 s (one onset),
  // and on top of it at 0.45 s the slow climb of the test above.
  std::vector<float> x = white_noise(kRateHz, kNoiseRms, 81);
  const size_t begin = 14400, end = 28800, climb_at = 21600;
  const std::vector<float> steady =
      white_noise(end - begin, kNoiseRms * std::sqrt(db_to_power(25)), 82);
  for (size_t i = begin; i < end; ++i) x[i] += steady[i - begin];
  add_climb(x, climb_at, kNoiseRms * kNoiseRms * db_to_power(25), -3.0, 20.0, 0.02, 83);
  OnsetOptions whole_band;
  whole_band.band_onsets = false;
  const auto onsets = detect_impact_onsets(make_track(x), whole_band);
  ASSERT_EQ(onsets.size(), 1u);
  EXPECT_NEAR(onsets[0].t_onset_s, static_cast<double>(begin) / kRateHz, 1e-3);
  // An octave band, against its own 20 ms before, sees the climb's 20 dB as
  // a rise (band_onsets.h): the default finds it there, inside the climb.
  const auto with_bands = detect_impact_onsets(make_track(x));
  ASSERT_EQ(with_bands.size(), 2u);
  EXPECT_NEAR(with_bands[0].t_onset_s, onsets[0].t_onset_s, 1e-9);
  EXPECT_GT(with_bands[1].band_high_hz, 0.0);
  EXPECT_GE(with_bands[1].t_onset_s, static_cast<double>(climb_at) / kRateHz);
  EXPECT_LE(with_bands[1].t_onset_s, static_cast<double>(climb_at) / kRateHz + 0.02);
}

TEST(OnsetDetector, PureNoiseHasNoOnsets) {
  // White noise, and gusty low-frequency "wind" (integrated noise with a slow swell).
  EXPECT_TRUE(detect_impact_onsets(make_track(white_noise(3 * kRateHz, kNoiseRms, 41))).empty());
  std::vector<float> wind = white_noise(3 * kRateHz, 1.0, 42);
  const std::vector<float> hiss = white_noise(wind.size(), 1e-4, 43);
  double state = 0;
  for (size_t i = 0; i < wind.size(); ++i) {
    state = 0.995 * state + 0.005 * wind[i];
    const double gust = 1.0 + 0.8 * std::sin(2 * M_PI * 0.7 * i / kRateHz);
    wind[i] = static_cast<float>(2.0 * gust * state) + hiss[i];
  }
  EXPECT_TRUE(detect_impact_onsets(make_track(wind)).empty());
  OnsetOptions fixed;
  fixed.highpass = HighpassChoice::kFixed;
  EXPECT_TRUE(detect_impact_onsets(make_track(wind), fixed).empty());
  // Digital silence, and a track shorter than one analysis window.
  EXPECT_TRUE(detect_impact_onsets(make_track(std::vector<float>(kRateHz, 0.0f))).empty());
  EXPECT_TRUE(detect_impact_onsets(make_track(std::vector<float>(10, 0.5f))).empty());
}

TEST(OnsetDetector, ClippedImpactIsStillLocatedAndFlagged) {
  std::vector<float> x = white_noise(kRateHz, 0.01, 51);
  const size_t at = 18003;
  add_click(x, at, 4.0, 0.01, 52);  // RMS 2: far past full scale
  for (float& v : x) v = std::clamp(v, -1.0f, 1.0f);
  const auto onsets = detect_impact_onsets(make_track(x));
  ASSERT_EQ(onsets.size(), 1u);
  EXPECT_NEAR(onsets[0].t_onset_s, static_cast<double>(at) / kRateHz, 0.5e-3);
  EXPECT_TRUE(onsets[0].clipped);
  EXPECT_GT(onsets[0].strength_db, 30.0);
}

TEST(OnsetDetector, DcOffsetAndRumbleDoNotHideOrFakeAnOnset) {
  std::vector<float> x = white_noise(kRateHz, kNoiseRms, 61);
  for (size_t i = 0; i < x.size(); ++i)  // DC plus a loud 40 Hz hum
    x[i] += static_cast<float>(0.2 + 0.1 * std::sin(2 * M_PI * 40.0 * i / kRateHz));
  add_click(x, 36000, 1e-6 * db_to_power(20), 0.003, 62);
  const auto onsets = detect_impact_onsets(make_track(x));
  ASSERT_EQ(onsets.size(), 1u);
  EXPECT_NEAR(onsets[0].t_onset_s, 36000.0 / kRateHz, 1e-3);
}

TEST(OnsetDetector, BadInputThrowsInputErrors) {
  io::AudioTrack no_rate;
  no_rate.samples.assign(1000, 0.0f);
  try {
    detect_impact_onsets(no_rate);
    FAIL() << "no exception";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kInput);
    EXPECT_NE(std::string(e.what()).find("sample rate"), std::string::npos);
  }
  OnsetOptions bad;
  bad.hop_ms = 5.0;  // longer than the window
  try {
    detect_impact_onsets(make_track(std::vector<float>(1000)), bad);
    FAIL() << "no exception";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kInput);
    EXPECT_EQ(e.field(), "hop_ms");
  }
  bad = {};
  bad.highpass_hz = 30000.0;
  EXPECT_THROW(detect_impact_onsets(make_track(std::vector<float>(1000)), bad), Error);
}

}  // namespace
}  // namespace fbd::audio
