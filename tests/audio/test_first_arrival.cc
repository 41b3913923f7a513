// The first-arrival picker: from the detector's coarse onset to the sample
// where the sound begins, on impacts whose rise is slow enough for the
// detector's onset to lag.
#include <gtest/gtest.h>

#include <cmath>

#include "fbd/audio/first_arrival.h"
#include "fbd/audio/onset_detector.h"
#include "fbd/core/error.h"
#include "signals.h"

namespace fbd::audio {
namespace {
using namespace testing;

// A thump whose amplitude climbs as t² over `rise_s` (a soft contact's force
// ramps up) before it decays.
void add_soft_impact(std::vector<float>& x, size_t at, double amplitude, double rise_s,
                     uint64_t seed) {
  const std::vector<float> burst = white_noise(static_cast<size_t>(0.15 * kRateHz), 1.0, seed);
  for (size_t i = 0; i < burst.size() && at + i < x.size(); ++i) {
    const double t = static_cast<double>(i) / kRateHz;
    const double envelope = std::min(1.0, (t / rise_s) * (t / rise_s)) * std::exp(-t / 0.03);
    x[at + i] += static_cast<float>(amplitude * envelope * burst[i]);
  }
}

// A soft impact's force ramps up: its sound climbs out of the noise with no
// sharp edge, and no picker can see it before it reaches the noise's level
// (at rise·√(noise/amplitude) for a t² climb). There the picker must not do
// worse than the detector, and stays within a millisecond of that point.
TEST(FirstArrival, IsNoLaterThanTheDetectorOnASoftRise) {
  const double noise = 0.001, amplitude = 0.03, rise_s = 0.008;
  const double visible_after_s = rise_s * std::sqrt(noise / amplitude);
  for (uint64_t seed = 1; seed <= 8; ++seed) {
    std::vector<float> x = white_noise(kRateHz, noise, 100 + seed);
    const size_t at = static_cast<size_t>(0.4 * kRateHz) + 37 * seed;
    add_soft_impact(x, at, amplitude, rise_s, seed);
    const io::AudioTrack track = make_track(x, 0.0);
    const auto onsets = detect_impact_onsets(track);
    ASSERT_EQ(onsets.size(), 1u) << seed;
    const double truth_s = static_cast<double>(at) / kRateHz;
    const FirstArrival a = pick_first_arrival(track, onsets[0], -1e9);
    ASSERT_TRUE(a.refined) << a.reason;
    EXPECT_LT(a.t_arrival_s, onsets[0].t_onset_s + 0.0001) << seed;
    EXPECT_NEAR(a.t_arrival_s, truth_s + visible_after_s, 0.001) << seed;
    EXPECT_GT(a.uncertainty_s, 0);
  }
}

// A hard impact starts at once: the picker finds the sample, at an SNR
// where the detector's envelope needs a while to clear its margin.
TEST(FirstArrival, FindsTheSampleOfASharpStart) {
  for (uint64_t seed = 1; seed <= 6; ++seed) {
    std::vector<float> x = white_noise(kRateHz, 0.002, 200 + seed);
    const size_t at = static_cast<size_t>(0.3 * kRateHz) + 53 * seed;
    add_soft_impact(x, at, 0.02, 0.0003, seed);
    const io::AudioTrack track = make_track(x, 0.0);
    const auto onsets = detect_impact_onsets(track);
    ASSERT_EQ(onsets.size(), 1u) << seed;
    const FirstArrival a = pick_first_arrival(track, onsets[0], -1e9);
    ASSERT_TRUE(a.refined) << a.reason;
    EXPECT_NEAR(a.t_arrival_s, static_cast<double>(at) / kRateHz, 0.00025) << seed;
    EXPECT_LT(a.uncertainty_s, 0.0005);
  }
}

TEST(FirstArrival, AQuietImpactInLowFrequencyNoiseIsPickedInItsBand) {
  // Rumble below the band (a 60 Hz hum much louder than the impact's start).
  std::vector<float> x = white_noise(kRateHz, 0.0005, 9);
  for (size_t i = 0; i < x.size(); ++i)
    x[i] += static_cast<float>(0.05 * std::sin(2 * M_PI * 60.0 * i / kRateHz));
  const size_t at = static_cast<size_t>(0.5 * kRateHz);
  add_click(x, at, db_to_power(-40), 0.01, 3);
  const io::AudioTrack track = make_track(x, 1.25);
  const auto onsets = detect_impact_onsets(track);
  ASSERT_FALSE(onsets.empty());
  const FirstArrival a = pick_first_arrival(track, onsets.back(), -1e9);
  ASSERT_TRUE(a.refined) << a.reason;
  EXPECT_NEAR(a.t_arrival_s, 1.25 + static_cast<double>(at) / kRateHz, 0.0002);
}

TEST(FirstArrival, KeepsTheCoarseOnsetWhenNoQuietPartPrecedesIt) {
  std::vector<float> x = white_noise(kRateHz / 2, 0.001, 4);
  add_click(x, 40, db_to_power(-20), 0.02, 5);  // the sound starts with the track
  const io::AudioTrack track = make_track(x);
  ImpactOnset coarse;
  coarse.t_onset_s = 41.0 / kRateHz;
  coarse.t_peak_s = 45.0 / kRateHz;
  const FirstArrival a = pick_first_arrival(track, coarse, -1e9);
  EXPECT_FALSE(a.refined);
  EXPECT_FALSE(a.reason.empty());
  EXPECT_DOUBLE_EQ(a.t_arrival_s, coarse.t_onset_s);
}

TEST(FirstArrival, TheNoisePartStopsAtAnEarlierSound) {
  std::vector<float> x = white_noise(kRateHz, 0.001, 6);
  const size_t first = static_cast<size_t>(0.30 * kRateHz);
  const size_t second = first + static_cast<size_t>(0.04 * kRateHz);
  add_click(x, first, db_to_power(-20), 0.002, 7);
  add_soft_impact(x, second, 0.3, 0.0003, 8);
  const io::AudioTrack track = make_track(x);
  auto onsets = detect_impact_onsets(track);
  ASSERT_EQ(onsets.size(), 2u);
  const FirstArrival a = pick_first_arrival(track, onsets[1], onsets[0].t_peak_s + 0.005);
  ASSERT_TRUE(a.refined) << a.reason;
  EXPECT_NEAR(a.t_arrival_s, static_cast<double>(second) / kRateHz, 0.00025);
}

TEST(FirstArrival, RefusesBadOptions) {
  const io::AudioTrack track = make_track(white_noise(4800, 0.01, 1));
  ImpactOnset coarse;
  coarse.t_onset_s = coarse.t_peak_s = 0.05;
  FirstArrivalOptions o;
  o.noise_s = 0;
  EXPECT_THROW(pick_first_arrival(track, coarse, -1e9, o), Error);
}

}  // namespace
}  // namespace fbd::audio
