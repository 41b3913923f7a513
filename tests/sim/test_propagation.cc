// Propagation to the microphone (delay, spreading, air absorption, ground
// reflection, reverb, microphone) and background noise.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>

#include "fbd/core/error.h"
#include "fbd/sim/ambient_noise.h"
#include "fbd/sim/impact_sound.h"
#include "fbd/sim/propagation.h"

namespace fbd::sim {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kFs = 48000;

PropagationConfig dry_config() {
  PropagationConfig c;
  c.air_absorption = false;
  c.ground_reflection = false;
  c.reverb = false;
  return c;
}

SourceSignal wood_hit(uint64_t seed) {
  Rng rng = make_rng(seed, 0, RngStream::kSound);
  ImpactParams p;
  p.duration_s = 0.15;
  return synthesize_impact(p, rng);
}

SourceSignal unit_impulse() {
  SourceSignal s;
  s.samples.assign(64, 0.0f);
  s.contact_index = 10;
  s.samples[10] = 1.0f;
  return s;
}

// Lag (in samples, sub-sample by parabolic interpolation) at which `y` best
// matches `x`, searched in [lo, hi].
double xcorr_lag(const std::vector<float>& y, const std::vector<float>& x, long lo, long hi) {
  auto corr = [&](long lag) {
    double acc = 0;
    for (size_t i = 0; i < x.size(); ++i) {
      const long j = static_cast<long>(i) + lag;
      if (j >= 0 && j < static_cast<long>(y.size()))
        acc += double(x[i]) * y[static_cast<size_t>(j)];
    }
    return acc;
  };
  long best = lo;
  double best_v = corr(lo);
  for (long lag = lo + 1; lag <= hi; ++lag) {
    const double v = corr(lag);
    if (v > best_v) best_v = v, best = lag;
  }
  const double a = corr(best - 1), b = best_v, c = corr(best + 1);
  return best + 0.5 * (a - c) / (a - 2 * b + c);
}

double rms(const std::vector<float>& x, size_t begin, size_t end) {
  double p = 0;
  for (size_t i = begin; i < end; ++i) p += double(x[i]) * x[i];
  return std::sqrt(p / static_cast<double>(end - begin));
}

// |X(f)| of x by a direct DFT.
double dft_magnitude(const std::vector<float>& x, double f) {
  std::complex<double> acc = 0;
  for (size_t i = 0; i < x.size(); ++i)
    acc += double(x[i]) * std::polar(1.0, -2 * kPi * f * static_cast<double>(i) / kFs);
  return std::abs(acc);
}

// Mean periodogram level over a band, from a direct DFT on a grid.
double band_power(const std::vector<float>& x, double f_lo, double f_hi) {
  double p = 0;
  int n = 0;
  for (double f = f_lo; f <= f_hi; f += (f_hi - f_lo) / 24, ++n) {
    const double m = dft_magnitude(x, f);
    p += m * m;
  }
  return p / n;
}

TEST(Propagation, SpeedOfSound) {
  EXPECT_NEAR(speed_of_sound_mps(20.0), 343.2, 0.1);
  EXPECT_NEAR(speed_of_sound_mps(0.0), 331.3, 1e-9);
  EXPECT_GT(speed_of_sound_mps(35.0), speed_of_sound_mps(-10.0));
  EXPECT_THROW(speed_of_sound_mps(-300.0), Error);
}

TEST(Propagation, AirAbsorptionMatchesIsoTable) {
  // ISO 9613-2 Table 2, 20 °C and 70 % relative humidity, in dB/km.
  EXPECT_NEAR(air_absorption_db_per_m(1000, 20, 70) * 1000, 5.0, 0.5);
  EXPECT_NEAR(air_absorption_db_per_m(4000, 20, 70) * 1000, 22.9, 1.5);
  EXPECT_NEAR(air_absorption_db_per_m(8000, 20, 70) * 1000, 76.6, 5.0);
  EXPECT_LT(air_absorption_db_per_m(125, 20, 70) * 1000, 0.6);
}

TEST(Propagation, OnsetLandsAtContactPlusFlightTime) {
  const SourceSignal src = wood_hit(1);
  const PropagationConfig c = dry_config();
  Rng rng(1);
  for (double d : {2.0, 7.77, 23.456, 50.0}) {
    for (double temperature_c : {-5.0, 20.0, 35.0}) {
      PropagationConfig ct = c;
      ct.temperature_c = temperature_c;
      const double t_contact_s = 0.0123;
      std::vector<float> mic(static_cast<size_t>(0.5 * kFs), 0.0f);
      const SourceArrival a = add_source(mic, src, t_contact_s, d, ct, rng);
      const double v = 331.3 * std::sqrt(1 + temperature_c / 273.15);
      const double expected_s = t_contact_s + d / v;
      EXPECT_NEAR(a.direct_arrival_s, expected_s, 1e-12);
      // The dry source's contact is at contact_index: measured lag + it = arrival.
      const double expected_lag = expected_s * kFs - static_cast<double>(src.contact_index);
      const double lag = xcorr_lag(mic, src.samples, static_cast<long>(expected_lag) - 50,
                                   static_cast<long>(expected_lag) + 50);
      EXPECT_NEAR(lag, expected_lag, 0.1) << "d=" << d << " T=" << temperature_c;
      // Nothing audible arrives before the direct sound.
      double peak = 0;
      for (float x : mic) peak = std::max(peak, static_cast<double>(std::abs(x)));
      const size_t arrival = static_cast<size_t>(expected_s * kFs);
      for (size_t i = 0; i + 2 < arrival; ++i) ASSERT_LT(std::abs(mic[i]), 0.01 * peak) << i;
    }
  }
}

TEST(Propagation, OnsetTimingSurvivesAirAbsorption) {
  const SourceSignal src = wood_hit(2);
  PropagationConfig c = dry_config();
  c.air_absorption = true;
  Rng rng(1);
  const double d = 45.3;
  std::vector<float> mic(static_cast<size_t>(0.5 * kFs), 0.0f);
  add_source(mic, src, 0.01, d, c, rng);
  const double expected_lag =
      (0.01 + d / speed_of_sound_mps(20.0)) * kFs - static_cast<double>(src.contact_index);
  const double lag = xcorr_lag(mic, src.samples, static_cast<long>(expected_lag) - 50,
                               static_cast<long>(expected_lag) + 50);
  EXPECT_NEAR(lag, expected_lag, 0.25);
}

TEST(Propagation, AmplitudeFallsAsOneOverDistance) {
  const SourceSignal src = wood_hit(3);
  const PropagationConfig c = dry_config();
  Rng rng(1);
  auto level_at = [&](double d) {
    std::vector<float> mic(static_cast<size_t>(0.6 * kFs), 0.0f);
    const SourceArrival a = add_source(mic, src, 0.0, d, c, rng);
    const size_t start = static_cast<size_t>(a.direct_arrival_s * kFs) - 100;
    return rms(mic, start, start + static_cast<size_t>(0.1 * kFs));
  };
  const double l5 = level_at(5.0), l10 = level_at(10.0), l40 = level_at(40.0);
  EXPECT_NEAR(l5 / l10, 2.0, 0.02);
  EXPECT_NEAR(l5 / l40, 8.0, 0.1);
  // At the 1 m reference the source is reproduced at its own level.
  EXPECT_NEAR(level_at(1.0) / rms(src.samples, src.contact_index,
                                  src.contact_index + static_cast<size_t>(0.1 * kFs)),
              1.0, 0.01);
}

TEST(Propagation, AirAbsorbsHighFrequenciesMoreAtLongRange) {
  PropagationConfig c = dry_config();
  c.air_absorption = true;
  c.spreading = false;  // isolate the absorption
  Rng rng(1);
  auto response_db = [&](double d, double f) {
    std::vector<float> mic(static_cast<size_t>(0.2 * kFs), 0.0f);
    add_source(mic, unit_impulse(), 0.0, d, c, rng);
    return 20 * std::log10(dft_magnitude(mic, f));
  };
  const double loss_8k = response_db(5, 8000) - response_db(50, 8000);
  const double loss_1k = response_db(5, 1000) - response_db(50, 1000);
  const double expected_8k = air_absorption_db_per_m(8000, 20, 50) * 45;
  EXPECT_GT(loss_8k, 2.0);
  EXPECT_NEAR(loss_8k, expected_8k, 0.3);
  EXPECT_LT(loss_1k, 0.5);
  EXPECT_GT(loss_8k, 4 * loss_1k);
}

TEST(Propagation, GroundReflectionArrivesFromImageSource) {
  PropagationConfig c = dry_config();
  c.ground_reflection = true;
  c.source_height_m = 1.0;
  c.mic_height_m = 1.5;
  c.ground_reflection_coefficient = 0.8;
  Rng rng(1);
  std::vector<float> mic(static_cast<size_t>(0.1 * kFs), 0.0f);
  const double d = 10.0;
  const SourceArrival a = add_source(mic, unit_impulse(), 0.0, d, c, rng);
  const double path = std::sqrt(d * d - 0.25 + 2.5 * 2.5);
  EXPECT_NEAR(a.reflected_path_m, path, 1e-9);
  const size_t i_direct = static_cast<size_t>(std::lround(d / a.speed_of_sound_mps * kFs));
  const size_t i_reflect = static_cast<size_t>(std::lround(path / a.speed_of_sound_mps * kFs));
  ASSERT_GT(i_reflect, i_direct + 20);
  // A band-limited impulse keeps its energy whatever its fractional position,
  // so the RMS amplitude around each arrival is that path's gain.
  auto amplitude_near = [&](size_t i) {
    double e = 0;
    for (size_t j = i - 12; j <= i + 12; ++j) e += double(mic[j]) * mic[j];
    return std::sqrt(e);
  };
  EXPECT_NEAR(amplitude_near(i_direct), 1.0 / d, 0.03 / d);
  EXPECT_NEAR(amplitude_near(i_reflect), 0.8 / path, 0.03 / path);
  EXPECT_LT(std::abs(mic[(i_direct + i_reflect) / 2]), 0.05 / d);
}

TEST(Propagation, ReverbTailDecaysAtRt60AndFollowsDirectSound) {
  PropagationConfig c = dry_config();
  c.reverb = true;
  c.rt60_s = 0.6;
  Rng rng(5);
  std::vector<float> mic(static_cast<size_t>(1.0 * kFs), 0.0f);
  const SourceArrival a = add_source(mic, unit_impulse(), 0.0, 10.0, c, rng);
  const size_t arrival = static_cast<size_t>(a.direct_arrival_s * kFs);
  for (size_t i = 0; i + 40 < arrival; ++i) ASSERT_LT(std::abs(mic[i]), 1e-9f);
  auto level_db = [&](double t0, double t1) {
    return 20 * std::log10(rms(mic, arrival + static_cast<size_t>(t0 * kFs),
                               arrival + static_cast<size_t>(t1 * kFs)));
  };
  // 60 dB per RT60: 0.2 s later the tail is 20 dB down.
  EXPECT_NEAR(level_db(0.1, 0.15) - level_db(0.3, 0.35), 20.0, 3.0);
  // Reverberant energy equals direct energy at the critical distance (3 m).
  double tail_energy = 0;
  for (size_t i = arrival + 100; i < mic.size(); ++i) tail_energy += double(mic[i]) * mic[i];
  EXPECT_NEAR(std::sqrt(tail_energy), 1.0 / 3.0, 0.05);
}

TEST(Propagation, SourcesMixLinearly) {
  const SourceSignal a = wood_hit(4), b = wood_hit(5);
  PropagationConfig c;  // defaults: absorption and ground reflection on
  Rng rng(1);
  std::vector<float> both(static_cast<size_t>(0.5 * kFs), 0.0f), only_a = both, only_b = both;
  add_source(both, a, 0.02, 12.0, c, rng);
  add_source(both, b, 0.05, 30.0, c, rng);
  add_source(only_a, a, 0.02, 12.0, c, rng);
  add_source(only_b, b, 0.05, 30.0, c, rng);
  for (size_t i = 0; i < both.size(); ++i) ASSERT_NEAR(both[i], only_a[i] + only_b[i], 1e-6);
}

TEST(Propagation, DeterministicPerSeed) {
  const SourceSignal src = wood_hit(6);
  PropagationConfig c;
  c.reverb = true;
  auto render = [&](uint64_t seed) {
    Rng rng = make_rng(seed, 0, RngStream::kPropagation);
    std::vector<float> mic(static_cast<size_t>(0.8 * kFs), 0.0f);
    add_source(mic, src, 0.01, 8.0, c, rng);
    finish_microphone(mic, c);
    return mic;
  };
  EXPECT_EQ(render(1), render(1));
  EXPECT_NE(render(1), render(2));
}

TEST(Propagation, MicrophoneHighPassRemovesDc) {
  PropagationConfig c;
  c.clipping = false;
  std::vector<float> mic(static_cast<size_t>(kFs), 0.5f);
  finish_microphone(mic, c);
  double mean = 0;
  for (size_t i = mic.size() / 2; i < mic.size(); ++i) mean += mic[i];
  mean /= static_cast<double>(mic.size() / 2);
  EXPECT_LT(std::abs(mean), 1e-4);
  // ... while a 1 kHz tone passes unchanged in level.
  std::vector<float> tone(static_cast<size_t>(kFs));
  for (size_t i = 0; i < tone.size(); ++i) tone[i] = 0.5f * std::sin(2 * kPi * 1000 * i / kFs);
  const double before = rms(tone, tone.size() / 2, tone.size());
  finish_microphone(tone, c);
  EXPECT_NEAR(rms(tone, tone.size() / 2, tone.size()) / before, 1.0, 0.01);
}

TEST(Propagation, ClippingCapsAtFullScale) {
  PropagationConfig c;
  c.mic_highpass = false;
  std::vector<float> loud(4800);
  for (size_t i = 0; i < loud.size(); ++i) loud[i] = 3.0f * std::sin(2 * kPi * 500 * i / kFs);
  std::vector<float> hard = loud, soft = loud;
  finish_microphone(hard, c);
  c.soft_clip = true;
  finish_microphone(soft, c);
  const auto peak = [](const std::vector<float>& x) {
    double p = 0;
    for (float v : x) p = std::max(p, static_cast<double>(std::abs(v)));
    return p;
  };
  EXPECT_FLOAT_EQ(peak(hard), 1.0f);
  EXPECT_LT(peak(soft), 1.0);
  EXPECT_GT(peak(soft), 0.99);
  // Quiet samples are untouched by the hard limit.
  EXPECT_FLOAT_EQ(hard[1], loud[1]);
}

TEST(Propagation, BadInputsAreInputErrors) {
  PropagationConfig c;
  Rng rng(1);
  std::vector<float> mic(1000, 0.0f);
  SourceSignal s = unit_impulse();
  s.sample_rate_hz = 44100;
  EXPECT_THROW(add_source(mic, s, 0.0, 5.0, c, rng), Error);
  try {
    add_source(mic, unit_impulse(), 0.0, 0.0, c, rng);
    FAIL() << "expected fbd::Error";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kInput);
    EXPECT_EQ(e.field(), "distance_m");
  }
  c.air_filter_taps = 100;
  EXPECT_THROW(add_source(mic, unit_impulse(), 0.0, 5.0, c, rng), Error);
}

// --- background noise -------------------------------------------------------

std::vector<float> noise(NoiseType type, uint64_t seed, double seconds) {
  Rng rng = make_rng(seed, 0, RngStream::kNoise);
  return generate_noise(type, static_cast<size_t>(seconds * kFs), rng);
}

// Coefficient of variation of short-window RMS: how much the level moves.
double level_variation(const std::vector<float>& x, double window_s) {
  const size_t w = static_cast<size_t>(window_s * kFs);
  std::vector<double> levels;
  for (size_t i = 0; i + w <= x.size(); i += w) levels.push_back(rms(x, i, i + w));
  double mean = 0, var = 0;
  for (double l : levels) mean += l;
  mean /= static_cast<double>(levels.size());
  for (double l : levels) var += (l - mean) * (l - mean);
  return std::sqrt(var / static_cast<double>(levels.size())) / mean;
}

TEST(AmbientNoise, UnitRmsAndDeterministic) {
  for (NoiseType t : {NoiseType::kAmbient, NoiseType::kWind, NoiseType::kBabble}) {
    const auto a = noise(t, 1, 1.0), b = noise(t, 1, 1.0), c = noise(t, 2, 1.0);
    EXPECT_NEAR(rms(a, 0, a.size()), 1.0, 1e-3) << to_string(t);
    EXPECT_EQ(a, b) << to_string(t);
    EXPECT_NE(a, c) << to_string(t);
    EXPECT_EQ(parse_noise_type(to_string(t)), t);
  }
  EXPECT_THROW(parse_noise_type("rain"), Error);
}

TEST(AmbientNoise, AmbientIsPink) {
  const auto x = noise(NoiseType::kAmbient, 3, 1.0);
  // Density falls 3 dB per octave: 4 octaves apart is 12 dB.
  const double ratio_db = 10 * std::log10(band_power(x, 180, 220) / band_power(x, 2880, 3520));
  EXPECT_NEAR(ratio_db, 12.0, 2.5);
  EXPECT_LT(level_variation(x, 0.1), 0.1);
}

TEST(AmbientNoise, WindIsLowAndGusty) {
  const auto x = noise(NoiseType::kWind, 4, 8.0);
  std::vector<float> head(x.begin(), x.begin() + static_cast<long>(kFs));
  EXPECT_GT(10 * std::log10(band_power(head, 30, 70) / band_power(head, 1800, 2200)), 30.0);
  EXPECT_GT(level_variation(x, 0.1), 0.25);
}

TEST(AmbientNoise, BabbleIsSpeechBandAndModulated) {
  const auto x = noise(NoiseType::kBabble, 5, 3.0);
  std::vector<float> head(x.begin(), x.begin() + static_cast<long>(kFs));
  EXPECT_GT(10 * std::log10(band_power(head, 400, 1200) / band_power(head, 7000, 9000)), 20.0);
  EXPECT_GT(level_variation(x, 0.05),
            1.5 * level_variation(noise(NoiseType::kAmbient, 5, 3.0), 0.05));
}

TEST(AmbientNoise, AddsAtRequestedSnr) {
  std::vector<float> mic(static_cast<size_t>(kFs), 0.0f);
  for (size_t i = 10000; i < 20000; ++i) mic[i] = 0.2f * std::sin(2 * kPi * 800 * i / kFs);
  const std::vector<float> clean = mic;
  Rng rng(9);
  add_noise_at_snr(mic, NoiseType::kAmbient, 10.0, rng, {}, 10000, 20000);
  std::vector<float> added(mic.size());
  for (size_t i = 0; i < mic.size(); ++i) added[i] = mic[i] - clean[i];
  const double snr_db = 20 * std::log10(rms(clean, 10000, 20000) / rms(added, 0, added.size()));
  EXPECT_NEAR(snr_db, 10.0, 0.05);
  std::vector<float> silent(100, 0.0f);
  EXPECT_THROW(add_noise_at_snr(silent, NoiseType::kWind, 10.0, rng), Error);
}

}  // namespace
}  // namespace fbd::sim
