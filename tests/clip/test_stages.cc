// The clip pipeline's stages one by one, on inputs made here.
#include <gtest/gtest.h>

#include <cmath>

#include "fbd/clip/contact_prior.h"
#include "fbd/clip/depth_clip.h"
#include "fbd/clip/event_choice.h"
#include "fbd/clip/frame_window.h"
#include "fbd/clip/impacts.h"
#include "fbd/core/error.h"

namespace fbd::clip {
namespace {

audio::ImpactOnset onset(double t, double db) {
  audio::ImpactOnset o;
  o.t_onset_s = o.t_peak_s = t;
  o.strength_db = db;
  return o;
}

vision::VideoEvent event_at(double t, vision::EventQuality q = vision::EventQuality::kGood) {
  vision::VideoEvent e;
  e.t_video_s = t;
  e.quality = q;
  return e;
}

TEST(ContactPrior, KnownDistancePutsTheContactOneFlightTimeEarlier) {
  const ContactPrior p = prior_from_distance(1.0, 34.3, 343.0, 0.02);
  EXPECT_EQ(p.kind, PriorKind::kKnownDistance);
  EXPECT_NEAR(p.t_key_s(), 0.9, 1e-12);
  EXPECT_TRUE(p.admits(0.919));
  EXPECT_FALSE(p.admits(0.921));
  EXPECT_FALSE(p.admits(0.879));
  const TimeSpan w = window_around(p, 0.15, 0.15);
  EXPECT_NEAR(w.t0_s, 0.75, 1e-12);
  EXPECT_NEAR(w.t1_s, 1.05, 1e-12);
  EXPECT_THROW(prior_from_distance(1.0, -1.0, 343.0, 0.02), Error);
  EXPECT_THROW(prior_from_distance(1.0, 1.0, 0.0, 0.02), Error);
}

TEST(ContactPrior, MaxDistanceBoundsTheContactBeforeTheOnset) {
  const ContactPrior p = prior_from_max_distance(2.0, 68.6, 343.0, 0.005);
  EXPECT_EQ(p.kind, PriorKind::kMaxDistance);
  EXPECT_NEAR(p.t_earliest_s, 1.8, 1e-12);
  EXPECT_NEAR(p.t_latest_s, 2.0, 1e-12);
  EXPECT_TRUE(p.admits(1.81));
  EXPECT_TRUE(p.admits(2.004));  // within the slack after the onset
  EXPECT_FALSE(p.admits(2.01));  // a contact cannot follow its own sound
  EXPECT_FALSE(p.admits(1.79));  // farther than the largest distance
  EXPECT_DOUBLE_EQ(p.outside_s(1.9), 0.0);
  EXPECT_THROW(prior_from_max_distance(2.0, 0.0, 343.0, 0.005), Error);
}

TEST(EventChoice, KnownDistanceTakesTheNearestAdmittedDetection) {
  const ContactPrior p = prior_from_distance(1.0, 34.3, 343.0, 0.02);
  const EventChoice c = choose_event({event_at(0.85), event_at(0.905), event_at(0.893)}, p);
  ASSERT_TRUE(c.found());
  EXPECT_EQ(c.index, 1);
  EXPECT_EQ(c.admitted, 2);
}

TEST(EventChoice, NamesDetectionsOutsideThePriorInsteadOfDroppingThemSilently) {
  const ContactPrior p = prior_from_distance(1.0, 34.3, 343.0, 0.02);
  const EventChoice c = choose_event({event_at(0.85), event_at(0.95)}, p);
  EXPECT_FALSE(c.found());
  EXPECT_NE(c.reason.find("-50.0 ms"), std::string::npos) << c.reason;
  EXPECT_NE(c.reason.find("+50.0 ms"), std::string::npos) << c.reason;
  EXPECT_EQ(choose_event({}, p).reason, "no video event");
}

TEST(EventChoice, MaxDistancePrefersTheBetterQualityDetection) {
  const ContactPrior p = prior_from_max_distance(1.0, 68.6, 343.0, 0.005);
  const EventChoice c = choose_event(
      {event_at(0.9, vision::EventQuality::kPoor), event_at(0.82, vision::EventQuality::kGood)}, p);
  ASSERT_TRUE(c.found());
  EXPECT_EQ(c.index, 1);
  EXPECT_NE(c.reason.find("2 video events"), std::string::npos) << c.reason;
}

TEST(EventChoice, MaxDistanceTakesTheDelayThatAlsoExplainsTheOtherSounds) {
  ContactPrior p = prior_from_max_distance(0.95, 68.6, 343.0, 0.005);
  p.onsets_s = {0.95, 1.25};
  // 0.80 s is 150 ms before its sound, and 1.10 s is too before the second
  // one: one distance for both. 0.93 s (a hand, a wobble) explains nothing.
  const EventChoice c = choose_event({event_at(0.80), event_at(0.93), event_at(1.10)}, p);
  ASSERT_TRUE(c.found());
  EXPECT_EQ(c.index, 0);
  // With nothing else to go by, the contact nearest before its sound.
  p.onsets_s = {0.95};
  EXPECT_EQ(choose_event({event_at(0.80), event_at(0.90)}, p).index, 1);
}

TEST(Impacts, GroupsCloseOnsetsAndDropsQuietOnes) {
  ImpactOptions o;
  o.group_gap_s = 0.3;
  o.max_groups = 2;
  const auto groups = group_impacts(
      {onset(3.0, 30), onset(1.0, 40), onset(1.1, 35), onset(2.0, 20), onset(5.0, 38)}, o);
  // 2.0 s is 20 dB below the loudest; of the three groups left, the two loudest.
  ASSERT_EQ(groups.size(), 2u);
  ASSERT_EQ(groups[0].onsets.size(), 2u);
  EXPECT_DOUBLE_EQ(groups[0].t_onset_s(), 1.0);
  EXPECT_DOUBLE_EQ(groups[1].t_onset_s(), 5.0);
  EXPECT_TRUE(group_impacts({}).empty());
}

TEST(Impacts, AGroupCentresOnItsLoudestWholeBandOnset) {
  // An onset found in one octave band alone is loud over that band's floor:
  // it keys a group only where the whole band heard nothing else.
  audio::ImpactOnset band = onset(1.05, 45);
  band.highpass_hz = 125;
  band.band_high_hz = 250;
  const auto groups = group_impacts({onset(1.0, 40), band, onset(1.1, 35)});
  ASSERT_EQ(groups.size(), 1u);
  EXPECT_DOUBLE_EQ(groups[0].t_onset_s(), 1.0);
  audio::ImpactOnset alone = band;
  alone.t_onset_s = 2.0;
  const auto only_band = group_impacts({alone});
  ASSERT_EQ(only_band.size(), 1u);
  EXPECT_DOUBLE_EQ(only_band[0].t_onset_s(), 2.0);
}

TEST(DepthClip, StartsLeadBeforeTheContactAndPadsOutsideTheAudio) {
  std::vector<float> audio(1000);
  for (size_t i = 0; i < audio.size(); ++i) audio[i] = static_cast<float>(i);
  // Audio starts at 10 s at 1 kHz; contact at 10.5 s; 100 samples with 20 of lead.
  const DepthClip d = cut_depth_clip(audio, 10.0, 1000, 10.5, 0.1, 0.02);
  ASSERT_EQ(d.samples.size(), 100u);
  EXPECT_EQ(d.contact_sample, 20);
  EXPECT_FLOAT_EQ(d.samples[20], 500.0f);
  EXPECT_FLOAT_EQ(d.samples[0], 480.0f);
  const DepthClip late = cut_depth_clip(audio, 10.0, 1000, 10.95, 0.1, 0.02);
  EXPECT_FLOAT_EQ(late.samples[69], 999.0f);
  EXPECT_FLOAT_EQ(late.samples[70], 0.0f);
  EXPECT_THROW(cut_depth_clip(audio, 10.0, 0, 10.5, 0.1, 0.02), Error);
}

TEST(FrameWindow, ThinsOnTheGridOfAnotherWindow) {
  FrameWindow w;
  for (int i = 0; i < 80; ++i) {
    w.t_s.push_back(i / 240.0);
    w.bgr.emplace_back();
  }
  // A 30 fps grid through frame 13: its frames here are 5, 13, 21, ...
  const auto idx = thin_on_grid(w, 30, 8 / 240.0, 13 / 240.0);
  ASSERT_GE(idx.size(), 9u);
  EXPECT_EQ(idx[0], 5u);
  EXPECT_EQ(idx[1], 13u);
  EXPECT_EQ(w.nearest_frame(13.4 / 240.0), 13u);
  EXPECT_EQ(thin_on_grid(w, 0, 1 / 240.0, 0).size(), w.size());
}

}  // namespace
}  // namespace fbd::clip
