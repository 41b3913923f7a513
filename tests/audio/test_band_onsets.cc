// Band onsets: impacts inside a louder sound, found in the octave band they
// rise in. Synthetic signals with known onsets, and real drum hits recorded
// by others (Debian's hydrogen-data) laid over one another.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iostream>

#include "fbd/audio/band_onsets.h"
#include "fbd/audio/first_arrival.h"
#include "fbd/audio/onset_detector.h"
#include "fbd/core/error.h"
#include "fbd/io/audio_file.h"
#include "signals.h"

namespace fbd::audio {
namespace {

namespace fs = std::filesystem;
using namespace fbd::audio::testing;

constexpr double kNoiseRms = 1e-3;  // -60 dBFS background

// A decaying tone from sample `at` (phase 0, so its energy starts there).
void add_ringing(std::vector<float>& x, size_t at, double amplitude, double hz, double tau_s) {
  for (size_t i = at; i < x.size(); ++i) {
    const double t = static_cast<double>(i - at) / kRateHz;
    x[i] += static_cast<float>(amplitude * std::exp(-t / tau_s) * std::sin(2 * M_PI * hz * t));
  }
}

double ms_between(double t_s, size_t sample) {
  return 1e3 * (t_s - static_cast<double>(sample) / kRateHz);
}

TEST(BandOnsets, AThumpInsideALouderRingingIsFoundInItsBand) {
  // A 3 kHz ringing 37 dB over the noise from 0.2 s, and 150 ms into it a
  // 100 Hz thump 10 dB quieter: the whole band rises by 0.4 dB there, the
  // 62.5-125 Hz band by about 50.
  std::vector<float> x = white_noise(kRateHz, kNoiseRms, 3);
  const size_t ring_at = 9600, thump_at = 16807;
  add_ringing(x, ring_at, 0.1, 3000, 0.5);
  add_ringing(x, thump_at, 0.1 / std::sqrt(10.0), 100, 0.03);
  const io::AudioTrack track = make_track(x, 2.0);

  OnsetOptions whole_band;
  whole_band.band_onsets = false;
  const auto whole = detect_impact_onsets(track, whole_band);
  ASSERT_EQ(whole.size(), 1u) << "the whole band hears the ringing only";
  EXPECT_NEAR(ms_between(whole[0].t_onset_s - 2.0, ring_at), 0.0, 1.0);

  const auto found = detect_impact_onsets(track);
  ASSERT_EQ(found.size(), 2u);
  EXPECT_DOUBLE_EQ(found[0].t_onset_s, whole[0].t_onset_s);
  EXPECT_DOUBLE_EQ(found[0].band_high_hz, 0.0);
  const ImpactOnset& thump = found[1];
  EXPECT_DOUBLE_EQ(thump.highpass_hz, 62.5);
  EXPECT_DOUBLE_EQ(thump.band_high_hz, 125.0);
  const double error_ms = ms_between(thump.t_onset_s - 2.0, thump_at);
  std::cout << "  thump: band onset " << error_ms << " ms from its start\n";
  EXPECT_GE(error_ms, -2.0);
  EXPECT_LE(error_ms, 8.0);  // a quarter of the band's 64 ms window at most, and less here
  EXPECT_GT(thump.strength_db, 40.0);

  // The first arrival, picked in the band, moves it nearer the start.
  FirstArrivalOptions in_band;
  in_band.highpass_hz = thump.highpass_hz;
  in_band.lowpass_hz = thump.band_high_hz;
  const FirstArrival arrival = pick_first_arrival(track, thump, found[0].t_peak_s, in_band);
  ASSERT_TRUE(arrival.refined) << arrival.reason;
  const double arrival_ms = ms_between(arrival.t_arrival_s - 2.0, thump_at);
  std::cout << "  thump: first arrival " << arrival_ms << " ms from its start\n";
  EXPECT_LE(std::fabs(arrival_ms), std::max(std::fabs(error_ms), 2.0));
}

TEST(BandOnsets, AClickIsFoundOnceAndPlacedWithinTwoMs) {
  std::vector<float> x = white_noise(kRateHz, kNoiseRms, 5);
  const size_t at = 24013;
  add_click(x, at, kNoiseRms * kNoiseRms * db_to_power(30), 0.004, 6);
  const auto found = detect_band_onsets(x, kRateHz, 0.0);
  ASSERT_EQ(found.size(), 1u) << "one impact, however many bands it rises in";
  // A decaying click's short window peaks below its first instant, so the
  // share it had filled at the crossing reads a little large: early by up to
  // a quarter of its 4 ms window.
  EXPECT_GE(ms_between(found[0].t_onset_s, at), -1.5);
  EXPECT_LE(ms_between(found[0].t_onset_s, at), 2.0);
  EXPECT_GE(found[0].band_low_hz, 500.0)
      << "a click's 30 dB rise is steepest where windows are short";
  EXPECT_GT(found[0].rise_db, 15.0);
  EXPECT_GE(found[0].t_peak_s, found[0].t_onset_s);
}

TEST(BandOnsets, NoiseHumAndWindGustsGiveNone) {
  // White noise; mains hum at 50, 100 and 150 Hz; and gusty low-frequency
  // "wind" (integrated noise whose level swells by 20 dB over 0.8 s).
  std::vector<float> x = white_noise(3 * kRateHz, kNoiseRms, 7);
  EXPECT_TRUE(detect_band_onsets(x, kRateHz, 0.0).empty());
  for (size_t i = 0; i < x.size(); ++i) {
    const double t = static_cast<double>(i) / kRateHz;
    x[i] += static_cast<float>(0.006 * std::sin(2 * M_PI * 50 * t) +
                               0.003 * std::sin(2 * M_PI * 100 * t) +
                               0.002 * std::sin(2 * M_PI * 150 * t));
  }
  EXPECT_TRUE(detect_band_onsets(x, kRateHz, 0.0).empty()) << "hum";
  const std::vector<float> drive = white_noise(x.size(), 1.0, 8);
  double state = 0;
  for (size_t i = 0; i < x.size(); ++i) {
    const double t = static_cast<double>(i) / kRateHz;
    state = 0.999 * state + 0.001 * drive[i];
    const double swell = std::pow(10.0, (10.0 + 10.0 * std::sin(2 * M_PI * t / 1.6)) / 20.0);
    x[i] += static_cast<float>(0.2 * swell * state);
  }
  EXPECT_TRUE(detect_band_onsets(x, kRateHz, 0.0).empty()) << "hum and wind";
  EXPECT_TRUE(detect_impact_onsets(make_track(x)).empty()) << "hum and wind, either detector";
}

TEST(BandOnsets, AFixedHighPassKeepsTheBandsBelowItOut) {
  std::vector<float> x = white_noise(kRateHz, kNoiseRms, 9);
  // A thump below 125 Hz only: it swells over 10 ms, so its start puts no
  // click above 200 Hz.
  const size_t at = 24001;
  for (size_t i = at; i < x.size(); ++i) {
    const double t = static_cast<double>(i - at) / kRateHz;
    const double swell = t < 0.01 ? 0.5 * (1 - std::cos(M_PI * t / 0.01)) : 1.0;
    x[i] += static_cast<float>(0.03 * swell * std::exp(-t / 0.03) * std::sin(2 * M_PI * 90 * t));
  }
  OnsetOptions fixed;
  fixed.highpass = HighpassChoice::kFixed;
  fixed.highpass_hz = 200;
  EXPECT_TRUE(detect_impact_onsets(make_track(x), fixed).empty());
  fixed.highpass_hz = 50;
  EXPECT_EQ(detect_impact_onsets(make_track(x), fixed).size(), 1u);
}

TEST(BandOnsets, BadOptionsAreInputErrors) {
  const std::vector<float> x = white_noise(kRateHz, kNoiseRms, 11);
  BandOnsetOptions o;
  o.band_edges_hz = {100};
  EXPECT_THROW(detect_band_onsets(x, kRateHz, 0.0, o), Error);
  o.band_edges_hz = {200, 100};
  EXPECT_THROW(detect_band_onsets(x, kRateHz, 0.0, o), Error);
  o = {};
  o.filter_order = 3;
  EXPECT_THROW(detect_band_onsets(x, kRateHz, 0.0, o), Error);
  o = {};
  o.threshold_db = 0;
  EXPECT_THROW(detect_band_onsets(x, kRateHz, 0.0, o), Error);
  o = {};
  EXPECT_THROW(detect_band_onsets(x, 0, 0.0, o), Error);
  EXPECT_TRUE(detect_band_onsets(std::vector<float>(100, 0.0f), kRateHz, 0.0).empty())
      << "too short for any band's window";
}

// A recorded kick drum 150 ms into a recorded crash cymbal's ringing, the
// kick's peak under the cymbal's: the whole band misses it, its low band
// does not.
TEST(RecordedBandHits, AKickInsideACrashCymbalIsFoundInItsBand) {
  const fs::path kit = "/usr/share/hydrogen/data/drumkits/GMRockKit";
  ASSERT_TRUE(fs::exists(kit / "Crash-Hard.wav") && fs::exists(kit / "Kick-Hard.wav"))
      << "hydrogen-data is not installed (scripts/install-deps.sh)";
  auto load = [&](const char* name) {
    io::AudioBuffer hit = io::read_audio_file(kit / name);
    if (hit.sample_rate_hz != kRateHz) hit = io::resample(hit, kRateHz);
    // From its own start: the first sample reaching 1% of its peak magnitude.
    float peak = 0;
    for (float v : hit.samples) peak = std::max(peak, std::fabs(v));
    size_t start = 0;
    while (std::fabs(hit.samples[start]) < 0.01f * peak) ++start;
    hit.samples.erase(hit.samples.begin(),
                      hit.samples.begin() + static_cast<std::ptrdiff_t>(start));
    return std::make_pair(hit.samples, peak);
  };
  const auto [crash, crash_peak] = load("Crash-Hard.wav");
  const auto [kick, kick_peak] = load("Kick-Hard.wav");
  std::vector<float> x = white_noise(2 * kRateHz, 0.00316 * crash_peak, 77);
  const size_t crash_at = static_cast<size_t>(0.4 * kRateHz);
  const size_t kick_at = crash_at + static_cast<size_t>(0.15 * kRateHz);
  const double kick_gain = 0.5 * crash_peak / kick_peak;  // half the cymbal's peak
  for (size_t i = 0; i < crash.size() && crash_at + i < x.size(); ++i) x[crash_at + i] += crash[i];
  for (size_t i = 0; i < kick.size() && kick_at + i < x.size(); ++i)
    x[kick_at + i] += static_cast<float>(kick_gain * kick[i]);
  const io::AudioTrack track = make_track(x);

  OnsetOptions whole_band;
  whole_band.band_onsets = false;
  const auto whole = detect_impact_onsets(track, whole_band);
  ASSERT_EQ(whole.size(), 1u) << "the whole band hears the cymbal only";
  const auto found = detect_impact_onsets(track);
  ASSERT_EQ(found.size(), 2u);
  EXPECT_GT(found[1].band_high_hz, 0.0);
  EXPECT_LE(found[1].band_high_hz, 250.0) << "a kick rises in its low bands";
  const double error_ms = ms_between(found[1].t_onset_s, kick_at);
  std::cout << "  kick: band onset " << error_ms << " ms from its start\n";
  EXPECT_GE(error_ms, -2.0);
  EXPECT_LE(error_ms, 10.0);
}

}  // namespace
}  // namespace fbd::audio
