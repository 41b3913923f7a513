// Impact synthesis (per-material character, onsets, determinism) and the
// recorded-sample library (onset finding, trimming, folder loading).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <filesystem>
#include <fstream>

#include <unistd.h>

#include "fbd/core/error.h"
#include "fbd/io/audio_file.h"
#include "fbd/sim/impact_sound.h"
#include "fbd/sim/sample_library.h"

namespace fbd::sim {
namespace {

namespace fs = std::filesystem;
constexpr double kPi = 3.14159265358979323846;

// Amplitude envelope of the first `n` samples: magnitude of the analytic
// signal (direct DFT, tail tapered against wrap-around), then a centred
// moving average over `smooth` samples to calm the beating between modes.
std::vector<double> analytic_envelope(const std::vector<float>& x, size_t n, size_t smooth) {
  n = std::min(n, x.size());
  std::vector<std::complex<double>> twiddle(n), spectrum(n);
  for (size_t k = 0; k < n; ++k) twiddle[k] = std::polar(1.0, -2 * kPi * k / n);
  std::vector<double> xw(n);
  for (size_t i = 0; i < n; ++i) {
    const double taper_from = 0.75 * n;
    const double w =
        i < taper_from ? 1.0 : 0.5 + 0.5 * std::cos(kPi * (i - taper_from) / (n - taper_from));
    xw[i] = x[i] * w;
  }
  for (size_t k = 0; k < n; ++k) {
    std::complex<double> acc = 0;
    for (size_t i = 0, idx = 0; i < n; ++i, idx = idx + k >= n ? idx + k - n : idx + k)
      acc += xw[i] * twiddle[idx];
    // Keep positive frequencies only (doubled): the analytic signal.
    spectrum[k] = k == 0 || 2 * k == n ? acc : (2 * k < n ? 2.0 * acc : 0.0);
  }
  std::vector<double> mag(n);
  for (size_t i = 0; i < n; ++i) {
    std::complex<double> acc = 0;
    // Only the first half of the spectrum is non-zero.
    for (size_t k = 0, idx = 0; 2 * k <= n; ++k, idx = idx + i >= n ? idx + i - n : idx + i)
      acc += spectrum[k] * std::conj(twiddle[idx]);
    mag[i] = std::abs(acc) / n;
  }
  std::vector<double> env(n);
  const long h = static_cast<long>(smooth / 2);
  for (long i = 0; i < static_cast<long>(n); ++i) {
    double acc = 0;
    int count = 0;
    for (long j = std::max(0L, i - h); j <= std::min<long>(n - 1, i + h); ++j, ++count)
      acc += mag[j];
    env[i] = acc / count;
  }
  return env;
}

struct OnsetShape {
  double rise_s = 0;          // 10% -> 90% of the envelope peak
  double to_half_peak_s = 0;  // contact -> envelope first at half its peak
};

OnsetShape onset_shape(const SourceSignal& s) {
  const auto e = analytic_envelope(s.samples, static_cast<size_t>(0.03 * s.sample_rate_hz),
                                   static_cast<size_t>(0.0005 * s.sample_rate_hz));
  const double peak = *std::max_element(e.begin(), e.end());
  auto first_reaching = [&](double fraction) {
    size_t i = 0;
    while (e[i] < fraction * peak) ++i;
    return static_cast<double>(i);
  };
  OnsetShape shape;
  shape.rise_s = (first_reaching(0.9) - first_reaching(0.1)) / s.sample_rate_hz;
  shape.to_half_peak_s =
      (first_reaching(0.5) - static_cast<double>(s.contact_index)) / s.sample_rate_hz;
  return shape;
}

// Peak-hold envelope over the last `window` samples.
std::vector<double> envelope(const std::vector<float>& x, size_t window) {
  std::vector<double> e(x.size(), 0.0);
  for (size_t i = 0; i < x.size(); ++i) {
    double m = 0;
    for (size_t j = i + 1 > window ? i + 1 - window : 0; j <= i; ++j)
      m = std::max(m, static_cast<double>(std::abs(x[j])));
    e[i] = m;
  }
  return e;
}

// Time from the envelope peak until it stays below -40 dB of the peak.
double decay_40db_s(const SourceSignal& s) {
  const auto e = envelope(s.samples, static_cast<size_t>(0.005 * s.sample_rate_hz));
  const auto peak_it = std::max_element(e.begin(), e.end());
  size_t last = 0;
  for (size_t i = 0; i < e.size(); ++i)
    if (e[i] > 0.01 * *peak_it) last = i;
  return static_cast<double>(last - static_cast<size_t>(peak_it - e.begin())) / s.sample_rate_hz;
}

// Power-weighted mean frequency from a direct DFT on a coarse grid.
double spectral_centroid_hz(const SourceSignal& s) {
  const size_t n = std::min<size_t>(s.samples.size(), 4800);
  double num = 0, den = 0;
  for (double f = 50; f < 20000; f += 50) {
    double re = 0, im = 0;
    for (size_t i = 0; i < n; ++i) {
      const double ph = 2 * kPi * f * static_cast<double>(i) / s.sample_rate_hz;
      re += s.samples[i] * std::cos(ph);
      im -= s.samples[i] * std::sin(ph);
    }
    const double p = re * re + im * im;
    num += f * p;
    den += p;
  }
  return num / den;
}

double peak_abs(const std::vector<float>& x) {
  double p = 0;
  for (float v : x) p = std::max(p, static_cast<double>(std::abs(v)));
  return p;
}

SourceSignal impact(Material m, uint64_t seed, double speed_mps = 3.0, double size_m = 0.1) {
  Rng rng = make_rng(seed, 0, RngStream::kSound);
  ImpactParams p;
  p.material = m;
  p.speed_mps = speed_mps;
  p.size_m = size_m;
  return synthesize_impact(p, rng);
}

TEST(ImpactSound, NothingPrecedesTheContactInstant) {
  for (Material m : kAllMaterials) {
    const SourceSignal s = impact(m, 7);
    ASSERT_EQ(s.sample_rate_hz, 48000);
    ASSERT_GT(s.contact_index, 0u) << to_string(m);
    ASSERT_GE(s.samples.size(), s.contact_index + 2400) << to_string(m);  // >= 50 ms
    for (size_t i = 0; i <= s.contact_index; ++i) ASSERT_EQ(s.samples[i], 0.0f) << to_string(m);
    EXPECT_GT(peak_abs(s.samples), 0.0) << to_string(m);
  }
}

TEST(ImpactSound, MetalRingsLongerThanWood) {
  for (uint64_t seed : {1, 2, 3}) {
    const double metal = decay_40db_s(impact(Material::kMetal, seed));
    const double wood = decay_40db_s(impact(Material::kWood, seed));
    EXPECT_GT(metal, 4 * wood) << "seed " << seed;
    EXPECT_GT(metal, 0.3);
    EXPECT_LT(wood, 0.15);
  }
}

TEST(ImpactSound, SoftObjectsBuildUpSlowerThanHardOnes) {
  for (uint64_t seed : {1, 2, 3}) {
    const OnsetShape wood = onset_shape(impact(Material::kWood, seed));
    const OnsetShape metal = onset_shape(impact(Material::kMetal, seed));
    const OnsetShape foam = onset_shape(impact(Material::kFoam, seed));
    const OnsetShape rubber = onset_shape(impact(Material::kRubber, seed));
    const OnsetShape plastic = onset_shape(impact(Material::kPlastic, seed));
    // Hard objects are loud within a fraction of a millisecond of contact.
    const double hard_half = std::max(wood.to_half_peak_s, metal.to_half_peak_s);
    EXPECT_LT(hard_half, 0.0004) << "seed " << seed;
    EXPECT_GT(std::min(foam.to_half_peak_s, rubber.to_half_peak_s), 0.001) << "seed " << seed;
    EXPECT_GT(plastic.to_half_peak_s, 3 * hard_half) << "seed " << seed;
    // Foam and rubber take several milliseconds to build to full level.
    const double hard_rise = std::max(wood.rise_s, metal.rise_s);
    EXPECT_LT(hard_rise, 0.0015) << "seed " << seed;
    EXPECT_GT(std::min(foam.rise_s, rubber.rise_s), 2 * hard_rise) << "seed " << seed;
  }
}

TEST(ImpactSound, FasterImpactIsLouderAndBrighter) {
  // Same seed: same object variation, only the speed differs.
  const SourceSignal slow = impact(Material::kWood, 11, 1.0);
  const SourceSignal fast = impact(Material::kWood, 11, 6.0);
  EXPECT_GT(peak_abs(fast.samples), 3 * peak_abs(slow.samples));
  EXPECT_GT(spectral_centroid_hz(fast), spectral_centroid_hz(slow));
}

TEST(ImpactSound, LargerObjectSoundsLower) {
  const SourceSignal small = impact(Material::kMetal, 5, 3.0, 0.05);
  const SourceSignal large = impact(Material::kMetal, 5, 3.0, 0.3);
  EXPECT_LT(spectral_centroid_hz(large), 0.5 * spectral_centroid_hz(small));
}

TEST(ImpactSound, DeterministicPerSeed) {
  const SourceSignal a = impact(Material::kPaper, 42);
  const SourceSignal b = impact(Material::kPaper, 42);
  const SourceSignal c = impact(Material::kPaper, 43);
  EXPECT_EQ(a.samples, b.samples);
  EXPECT_EQ(a.contact_index, b.contact_index);
  EXPECT_NE(a.samples, c.samples);
}

TEST(ImpactSound, HumanMotionPresets) {
  Rng rng = make_rng(3, 0, RngStream::kSound);
  const SourceSignal step = synthesize_footstep({}, rng);
  HammerStrikeParams on_concrete;
  on_concrete.surface = StrikeSurface::kConcrete;
  const SourceSignal hammer_wood = synthesize_hammer_strike({}, rng);
  const SourceSignal hammer_concrete = synthesize_hammer_strike(on_concrete, rng);
  for (const SourceSignal* s : {&step, &hammer_wood, &hammer_concrete})
    for (size_t i = 0; i <= s->contact_index; ++i) ASSERT_EQ(s->samples[i], 0.0f);
  // A heel strike is soft and quiet; a hammer blow is sharp and loud.
  EXPECT_GT(onset_shape(step).to_half_peak_s, 0.0015);
  EXPECT_LT(onset_shape(hammer_wood).to_half_peak_s, 0.0004);
  EXPECT_LT(onset_shape(hammer_concrete).to_half_peak_s, 0.0004);
  EXPECT_GT(peak_abs(hammer_wood.samples), 5 * peak_abs(step.samples));
  // The wooden board resonates lower than the concrete slab.
  EXPECT_LT(spectral_centroid_hz(hammer_wood), spectral_centroid_hz(hammer_concrete));
}

TEST(ImpactSound, BadParametersAreInputErrors) {
  Rng rng = make_rng(1, 0, RngStream::kSound);
  ImpactParams p;
  p.size_m = -0.1;
  try {
    synthesize_impact(p, rng);
    FAIL() << "expected fbd::Error";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kInput);
    EXPECT_EQ(e.field(), "size_m");
  }
  p = {};
  p.sample_rate_hz = 0;
  EXPECT_THROW(synthesize_impact(p, rng), Error);
}

// --- recorded samples -------------------------------------------------------

// A decaying two-tone hit starting at `onset_s` after quiet noise.
std::vector<float> fake_hit(int rate_hz, double onset_s, double length_s, uint64_t seed) {
  Rng rng(seed);
  std::normal_distribution<double> noise(0.0, 1e-3);
  std::vector<float> x(static_cast<size_t>(length_s * rate_hz));
  for (size_t i = 0; i < x.size(); ++i) {
    const double t = static_cast<double>(i) / rate_hz - onset_s;
    double v = noise(rng);
    if (t >= 0)
      v += 0.6 * std::exp(-t / 0.03) *
           (std::sin(2 * kPi * 700 * t) + 0.5 * std::sin(2 * kPi * 2300 * t));
    x[i] = static_cast<float>(v);
  }
  return x;
}

TEST(SampleLibrary, FindsOnsetAfterNoiseFloor) {
  const std::vector<float> x = fake_hit(48000, 0.1, 0.4, 1);
  const size_t onset = find_onset_index(x, 48000);
  // Threshold is 10% of the peak: a few samples into the first rising cycle.
  EXPECT_GE(onset, 4800u);
  EXPECT_LE(onset, 4800u + 10);
}

TEST(SampleLibrary, PrepareResamplesAndPutsOnsetAtPreRoll) {
  SampleLibraryOptions o;
  const std::vector<float> x = fake_hit(44100, 0.05, 0.3, 2);
  const RecordedImpact r = SampleLibrary::prepare(x, 44100, "fake", o);
  EXPECT_EQ(r.signal.sample_rate_hz, 48000);
  EXPECT_EQ(r.signal.contact_index, 96u);  // 2 ms at 48 kHz
  EXPECT_NEAR(peak_abs(r.signal.samples), 1.0, 1e-6);
  // Duration follows the new rate: 0.25 s after the onset plus the pre-roll.
  EXPECT_NEAR(static_cast<double>(r.signal.samples.size()), 96 + 0.25 * 48000, 60);
  // The onset really sits at contact_index: quiet before, loud at it.
  const size_t refound = find_onset_index(r.signal.samples, 48000, o);
  EXPECT_LE(std::abs(static_cast<long>(refound) - 96), 1);
}

TEST(SampleLibrary, SilentBufferIsInputError) {
  std::vector<float> silent(4800, 0.0f);
  EXPECT_THROW(SampleLibrary::prepare(silent, 48000, "silent"), Error);
}

struct TempDir {
  fs::path path;
  explicit TempDir(const std::string& name)
      : path(fs::temp_directory_path() / ("fbd_sound_" + name + std::to_string(::getpid()))) {
    fs::remove_all(path);
    fs::create_directories(path);
  }
  ~TempDir() { fs::remove_all(path); }
};

TEST(SampleLibrary, LoadsFolderSkippingBadFiles) {
  TempDir dir("lib");
  io::AudioBuffer a;
  a.sample_rate_hz = 44100;
  a.samples = fake_hit(44100, 0.02, 0.2, 3);
  io::write_wav(dir.path / "b_hit.wav", a, true);
  a.sample_rate_hz = 48000;
  a.samples = fake_hit(48000, 0.01, 0.1, 4);
  fs::create_directories(dir.path / "sub");
  io::write_wav(dir.path / "sub" / "a_hit.wav", a, true);
  std::ofstream(dir.path / "broken.wav") << "not audio";
  std::ofstream(dir.path / "notes.txt") << "ignored";

  const SampleLibrary lib = SampleLibrary::load(dir.path);
  ASSERT_EQ(lib.size(), 2u);
  for (const RecordedImpact& r : lib.impacts()) {
    EXPECT_EQ(r.signal.sample_rate_hz, 48000);
    EXPECT_EQ(r.signal.contact_index, 96u);
    EXPECT_LT(peak_abs({r.signal.samples.begin(), r.signal.samples.begin() + 90}), 0.1);
  }
  Rng rng(1);
  const RecordedImpact& picked = lib.pick(rng);
  EXPECT_FALSE(picked.signal.samples.empty());
}

TEST(SampleLibrary, MissingOrEmptyFolderIsInputError) {
  TempDir dir("empty");
  for (const fs::path& p : {dir.path, dir.path / "missing"}) {
    try {
      SampleLibrary::load(p);
      FAIL() << "expected fbd::Error for " << p;
    } catch (const Error& e) {
      EXPECT_EQ(e.kind(), ErrorKind::kInput);
      EXPECT_EQ(e.subject(), p.string());
    }
  }
  std::ofstream(dir.path / "broken.flac") << "not audio";
  EXPECT_THROW(SampleLibrary::load(dir.path), Error);
}

TEST(SampleLibrary, RealDrumHitsFromHydrogen) {
  const fs::path kit = "/usr/share/hydrogen/data/drumkits/GMRockKit";  // in hydrogen-data
  if (!fs::is_directory(kit)) GTEST_SKIP() << "hydrogen-data not installed";
  SampleLibraryOptions o;
  o.max_files = 6;
  o.max_duration_s = 0.5;
  const SampleLibrary lib = SampleLibrary::load(kit, o);
  ASSERT_EQ(lib.size(), 6u);
  for (const RecordedImpact& r : lib.impacts()) {
    const auto& x = r.signal.samples;
    ASSERT_EQ(r.signal.contact_index, 96u) << r.path;
    // The onset is the first sample above threshold, and it sits at the contact index.
    EXPECT_GE(r.onset_threshold, 0.1) << r.path;
    EXPECT_LE(peak_abs({x.begin(), x.begin() + 96}), r.onset_threshold + 1e-6) << r.path;
    EXPECT_GT(std::abs(x[96]), r.onset_threshold - 1e-6) << r.path;
    EXPECT_NEAR(peak_abs(x), 1.0, 1e-6) << r.path;
    EXPECT_LE(x.size(), 96u + 24000u);
  }
}

}  // namespace
}  // namespace fbd::sim
