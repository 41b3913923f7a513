// Onsets in recordings: fbd-simulate's clips (decoded from their AAC tracks,
// truth from the simulator) and real drum hits recorded by others (Debian's
// hydrogen-data), placed at known positions.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iostream>

#include "../support/temp_dir.h"
#include "fbd/audio/onset_detector.h"
#include "fbd/core/log.h"
#include "fbd/io/audio_file.h"
#include "fbd/io/manifest.h"
#include "fbd/io/media_reader.h"
#include "fbd/io/truth.h"
#include "fbd/sim/dataset_writer.h"
#include "fbd/sim/sim_config.h"
#include "signals.h"

namespace fbd::audio {
namespace {

namespace fs = std::filesystem;

struct SimulatedClip {
  io::ClipTruth truth;
  io::AudioTrack audio;
};

class SimulatedClips : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    log::set_level(log::Level::kWarn);
    dir_ = new fbd::testing::TempDir();
    sim::SimulationConfig c = sim::simulation_profile("tiny");
    c.out = dir_->path();
    c.clips = 8;
    c.distractor_sound_share = 1.0;  // every clip has an off-screen impact or footstep
    const sim::SimulationSummary s = sim::simulate_dataset(c);
    ASSERT_TRUE(s.failed.empty());
    const io::Manifest m = io::read_manifest(dir_->path() / "manifest.csv");
    clips_ = new std::vector<SimulatedClip>();
    for (const auto& e : m.entries) {
      io::MediaReader reader(m.resolve(e.video));
      clips_->push_back({io::read_truth(dir_->path() / "truth" / (e.clip_id + ".json")),
                         reader.read_audio(48000)});
    }
  }
  static void TearDownTestSuite() {
    delete clips_;
    delete dir_;
  }
  static fbd::testing::TempDir* dir_;
  static std::vector<SimulatedClip>* clips_;
};
fbd::testing::TempDir* SimulatedClips::dir_ = nullptr;
std::vector<SimulatedClip>* SimulatedClips::clips_ = nullptr;

// Signed error (ms) of the candidate nearest to t_s; +inf without candidates.
double nearest_error_ms(const std::vector<ImpactOnset>& onsets, double t_s) {
  double best = INFINITY;
  for (const ImpactOnset& o : onsets)
    if (std::fabs(o.t_onset_s - t_s) * 1e3 < std::fabs(best)) best = (o.t_onset_s - t_s) * 1e3;
  return best;
}

TEST_F(SimulatedClips, FirstImpactOnsetFollowsTheTrueArrivalWithinMilliseconds) {
  ASSERT_FALSE(clips_->empty());
  double worst_ms = -INFINITY, earliest_ms = INFINITY;
  for (const SimulatedClip& clip : *clips_) {
    SCOPED_TRACE(clip.truth.entry.clip_id);
    // Heel strikes sit mostly below the 200 Hz high-pass (docs/audio-events.md).
    if (clip.truth.entry.motion == "walking") continue;
    const auto onsets = detect_impact_onsets(clip.audio);
    double first_arrival_s = INFINITY;
    for (const io::TruthEvent& ev : clip.truth.events)
      if (ev.audible) first_arrival_s = std::min(first_arrival_s, ev.t_audio_arrival_s);
    ASSERT_TRUE(std::isfinite(first_arrival_s));
    // The first candidate at or after a guard before the arrival is the impact.
    const double guard_s = 0.003;
    auto it = std::find_if(onsets.begin(), onsets.end(), [&](const ImpactOnset& o) {
      return o.t_onset_s >= first_arrival_s - guard_s;
    });
    ASSERT_NE(it, onsets.end());
    const double error_ms = 1e3 * (it->t_onset_s - first_arrival_s);
    std::cout << "  " << clip.truth.entry.clip_id << " " << clip.truth.entry.material << " "
              << clip.truth.entry.motion << " d=" << clip.truth.distance_m
              << " m snr=" << clip.truth.snr_db << " dB: onset error " << error_ms
              << " ms, strength " << it->strength_db << " dB, " << onsets.size() << " candidates\n";
    // Measured -0.2 .. +1.9 ms (the soft foam latest); AAC pre-echo may lead a little.
    EXPECT_GE(error_ms, -0.5);
    EXPECT_LE(error_ms, 2.5);
    worst_ms = std::max(worst_ms, error_ms);
    earliest_ms = std::min(earliest_ms, error_ms);
  }
  std::cout << "  onset error range " << earliest_ms << " .. " << worst_ms << " ms\n";
}

TEST_F(SimulatedClips, DistractorSoundsAppearAsExtraCandidates) {
  int distractors = 0, found = 0;
  for (const SimulatedClip& clip : *clips_) {
    const auto onsets = detect_impact_onsets(clip.audio);
    const double t_end = clip.audio.t_start_s + clip.audio.duration_s();
    for (const io::DistractorSound& d : clip.truth.distractor_sounds) {
      // Footsteps sit mostly below the 200 Hz high-pass: a documented miss.
      if (d.kind != "impact") continue;
      // An impact inside a louder one's ringing can be masked (documented): judge
      // only distractors at least 60 ms from every audible collision sound.
      bool masked = false;
      for (const io::TruthEvent& ev : clip.truth.events)
        masked |= ev.audible && std::fabs(ev.t_audio_arrival_s - d.t_audio_arrival_s) < 0.06;
      if (masked) continue;
      if (d.t_audio_arrival_s < clip.audio.t_start_s || d.t_audio_arrival_s > t_end - 0.02)
        continue;
      ++distractors;
      const double error_ms = nearest_error_ms(onsets, d.t_audio_arrival_s);
      std::cout << "  " << clip.truth.entry.clip_id << " distractor " << d.kind << " at "
                << d.distance_m << " m: nearest candidate " << error_ms << " ms\n";
      if (error_ms > -1.0 && error_ms < 5.0) ++found;
    }
  }
  if (distractors == 0) GTEST_SKIP() << "no distractor sound in these clips";
  EXPECT_GE(found, 1);
}

}  // namespace
}  // namespace fbd::audio

namespace fbd::audio {
namespace {

TEST(RecordedHits, HydrogenDrumHitsPlacedInNoiseAreFound) {
  const fs::path kit = "/usr/share/hydrogen/data/drumkits/GMRockKit";
  if (!fs::exists(kit))
    GTEST_SKIP() << "hydrogen-data is not installed (apt-get install hydrogen-data)";
  int tested = 0;
  for (const char* name : {"Kick-Hard.wav", "Snare-Hard.wav", "HatClosed-Med.wav", "Tom1-Soft.wav",
                           "SideStick-Hard.wav", "Cowbell-Soft.wav"}) {
    if (!fs::exists(kit / name)) continue;
    SCOPED_TRACE(name);
    io::AudioBuffer hit = io::read_audio_file(kit / name);
    if (hit.sample_rate_hz != testing::kRateHz) hit = io::resample(hit, testing::kRateHz);
    // The hit's own start, defined independently of the detector: the first
    // sample reaching 1% of its peak magnitude.
    float peak = 0;
    for (float v : hit.samples) peak = std::max(peak, std::fabs(v));
    ASSERT_GT(peak, 0.0f);
    size_t start = 0;
    while (std::fabs(hit.samples[start]) < 0.01f * peak) ++start;
    // Into 1 s of noise 50 dB under the hit's peak, its start at 0.4 s.
    std::vector<float> x = testing::white_noise(testing::kRateHz, 0.00316 * peak, 77);
    const size_t at = static_cast<size_t>(0.4 * testing::kRateHz);
    for (size_t i = start; i < hit.samples.size() && at + i - start < x.size(); ++i)
      x[at + i - start] += hit.samples[i];
    const auto onsets = detect_impact_onsets(testing::make_track(x, 10.0));
    ASSERT_FALSE(onsets.empty());
    const double error_ms = 1e3 * (onsets[0].t_onset_s - (10.0 + 0.4));
    std::cout << "  " << name << ": onset error " << error_ms << " ms, strength "
              << onsets[0].strength_db << " dB, " << onsets.size() << " candidates\n";
    EXPECT_GE(error_ms, -1.0);
    EXPECT_LE(error_ms, 2.0);
    ++tested;
  }
  if (tested == 0) GTEST_SKIP() << "no GMRockKit samples found";
}

}  // namespace
}  // namespace fbd::audio
