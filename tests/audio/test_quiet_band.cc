// The high-pass chosen from a recording's quiet part, and what it buys: a
// thump below 200 Hz found in a quiet background, while wind and hum keep
// the cutoff up.
#include <gtest/gtest.h>

#include <cmath>

#include "fbd/audio/onset_detector.h"
#include "fbd/audio/quiet_band.h"
#include "fbd/core/error.h"
#include "signals.h"

namespace fbd::audio {
namespace {

using namespace fbd::audio::testing;

constexpr double kNoiseRms = 1e-3;

// Integrated white noise with slow gusts: energy piled up below ~40 Hz and
// falling 6 dB per octave above, as wind on a microphone.
std::vector<float> windy(size_t n, double level, uint64_t seed) {
  std::vector<float> w = white_noise(n, 1.0, seed);
  double state = 0;
  for (size_t i = 0; i < n; ++i) {
    state = 0.995 * state + 0.005 * w[i];
    const double gust = 1.0 + 0.8 * std::sin(2 * M_PI * 0.7 * i / kRateHz);
    w[i] = static_cast<float>(level * gust * state);
  }
  return w;
}

// A heel strike's dull thump: a decaying 60 Hz cycle train, nothing above 200 Hz to speak of.
void add_thump(std::vector<float>& x, size_t at, double amplitude) {
  for (size_t i = 0; at + i < x.size() && i < static_cast<size_t>(0.08 * kRateHz); ++i) {
    const double t = static_cast<double>(i) / kRateHz;
    x[at + i] += static_cast<float>(amplitude * std::sin(2 * M_PI * 60 * t) * std::exp(-t / 0.02));
  }
}

TEST(QuietBand, WhiteBackgroundLetsTheCutoffDownWindAndHumKeepItUp) {
  const std::vector<float> white = white_noise(3 * kRateHz, kNoiseRms, 5);
  EXPECT_NEAR(highpass_from_quiet_part(white, kRateHz), 35.36, 0.1);
  std::vector<float> wind = white;
  const std::vector<float> gusts = windy(wind.size(), 2.0, 6);
  for (size_t i = 0; i < wind.size(); ++i) wind[i] += gusts[i];
  EXPECT_DOUBLE_EQ(highpass_from_quiet_part(wind, kRateHz), 200.0);
  std::vector<float> hum = white;
  for (size_t i = 0; i < hum.size(); ++i)
    hum[i] += static_cast<float>(0.01 * std::sin(2 * M_PI * 50 * static_cast<double>(i) / kRateHz));
  const double hum_cutoff = highpass_from_quiet_part(hum, kRateHz);
  EXPECT_GT(hum_cutoff, 60.0) << "the 50 Hz hum stays out";
  // Too short to judge, and bad options.
  EXPECT_DOUBLE_EQ(highpass_from_quiet_part(std::vector<float>(100, 0.0f), kRateHz), 200.0);
  QuietBandOptions bad;
  bad.min_hz = 0;
  EXPECT_THROW(highpass_from_quiet_part(white, kRateHz, bad), Error);
}

TEST(QuietBand, AThumpBelowTheFixedCutoffIsFoundAndItsOnsetPlaced) {
  std::vector<float> x = white_noise(3 * kRateHz, kNoiseRms, 8);
  const size_t at = 60011;
  add_thump(x, at, 0.02);
  const io::AudioTrack track = make_track(x);
  OnsetOptions fixed;
  fixed.highpass = HighpassChoice::kFixed;
  EXPECT_TRUE(detect_impact_onsets(track, fixed).empty()) << "the fixed 200 Hz removes the thump";
  const OnsetOptions quiet;  // the default
  ASSERT_EQ(quiet.highpass, HighpassChoice::kFromQuietPart);
  const auto found = detect_impact_onsets(track, quiet);
  ASSERT_EQ(found.size(), 1u);
  EXPECT_NEAR(found[0].t_onset_s, track.time_of_sample_s(at), 3e-3);
  EXPECT_LT(chosen_highpass_hz(x, kRateHz, quiet), 60.0);
  EXPECT_DOUBLE_EQ(found[0].highpass_hz, chosen_highpass_hz(x, kRateHz, quiet));
  EXPECT_DOUBLE_EQ(chosen_highpass_hz(x, kRateHz, fixed), 200.0);
  // A click both filters find keeps the 200 Hz onset, through the cutoff
  // chosen beforehand as well (clip::find_impacts chooses it once).
  std::vector<float> both = x;
  add_click(both, 2 * kRateHz + 17, kNoiseRms * kNoiseRms * db_to_power(30), 0.004, 11);
  const double cutoff_hz = chosen_highpass_hz(both, kRateHz, quiet);
  ASSERT_LT(cutoff_hz, 200.0);
  const auto two = detect_impact_onsets_below(both, kRateHz, 0.0, quiet, cutoff_hz);
  ASSERT_EQ(two.size(), 2u);
  EXPECT_LT(two[0].highpass_hz, 200.0);  // the thump
  EXPECT_DOUBLE_EQ(two[1].highpass_hz, 200.0);
  EXPECT_NEAR(two[1].t_onset_s, (2.0 * kRateHz + 17) / kRateHz, 1e-3);
  EXPECT_EQ(parse_highpass_choice("quiet-part"), HighpassChoice::kFromQuietPart);
  EXPECT_THROW(parse_highpass_choice("auto"), Error);
  // In wind the cutoff stays at 200 Hz and the wind makes no onset.
  std::vector<float> w = windy(x.size(), 2.0, 9);
  const std::vector<float> hiss = white_noise(w.size(), 1e-4, 10);
  for (size_t i = 0; i < w.size(); ++i) w[i] += hiss[i];
  EXPECT_DOUBLE_EQ(chosen_highpass_hz(w, kRateHz, quiet), 200.0);
  EXPECT_TRUE(detect_impact_onsets(make_track(w), quiet).empty());
}

}  // namespace
}  // namespace fbd::audio
