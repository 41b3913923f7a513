#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <opencv2/imgproc.hpp>
#include <set>

#include "fbd/core/error.h"
#include "fbd/dataset/multi_collision.h"

namespace fbd::dataset {
namespace {

constexpr int kCrop = 64;
constexpr int kFrames = 72;  // 0.3 s at 240 fps
constexpr int kRate = 48000;
constexpr int kCollisionFrame = 36;
constexpr double kFps = 240.0;

struct Look {
  std::string object, material;
  bool square = false, textured = false;
};

// A synthetic sequence: a disc or square crossing a plain or textured
// background, its collision a third of a frame after frame 36, a click
// `delay_s` later in the audio over a faint hum of its own phase.
MultiSource make_source(int index, Split split, const Look& look, double delay_s) {
  MultiSource s;
  s.id = "s" + std::to_string(index);
  s.split = split;
  s.object = look.object;
  s.material = look.material;
  const double t0 = 1.0 + 3.37 * index;
  cv::Mat background(kCrop, kCrop, CV_8UC3, cv::Scalar(40 + 20 * index, 90, 160));
  if (look.textured) {
    cv::RNG rng(100 + index);
    rng.fill(background, cv::RNG::UNIFORM, 0, 256);
  }
  const cv::Scalar colour(230, 40 + 30 * index, 20);
  for (int k = 0; k < kFrames; ++k) {
    s.t_video_s.push_back(t0 + k / kFps);
    const cv::Point c(8 + (k * (5 + index)) / 8, 12 + (k * (2 + index % 3)) / 6);
    cv::Mat img = background.clone(), mask = cv::Mat::zeros(kCrop, kCrop, CV_8UC1);
    if (look.square) {
      cv::rectangle(img, {c.x - 5, c.y - 5, 11, 11}, colour, cv::FILLED);
      cv::rectangle(mask, {c.x - 5, c.y - 5, 11, 11}, 1, cv::FILLED);
    } else {
      cv::circle(img, c, 6, colour, cv::FILLED);
      cv::circle(mask, c, 6, 1, cv::FILLED);
    }
    s.crop.push_back(img);
    s.crop_mask.push_back(mask);
  }
  s.t_collision_s = s.t_video_s[kCollisionFrame] + 0.33 / kFps;
  s.audio_rate_hz = kRate;
  s.audio_t0_s = t0 - 0.02;
  s.audio.resize(static_cast<size_t>(0.45 * kRate));
  for (size_t n = 0; n < s.audio.size(); ++n)
    s.audio[n] = 0.002f * static_cast<float>(std::sin(2 * M_PI * 50 * n / kRate + index));
  const double onset = s.t_collision_s + delay_s;
  const int64_t on = std::llround((onset - s.audio_t0_s) * kRate);
  for (int n = 0; n < 600; ++n)
    s.audio[static_cast<size_t>(on + n)] +=
        static_cast<float>(0.4 * std::exp(-n / 90.0) * std::sin(2 * M_PI * 2100 * n / kRate + 0.3));
  s.onsets_s = {s.audio_t0_s + static_cast<double>(on) / kRate};
  const int64_t first = on - std::llround(0.010 * kRate);
  s.a_impact_t0_s = s.audio_t0_s + static_cast<double>(first) / kRate;
  s.a_impact.assign(s.audio.begin() + first, s.audio.begin() + first + 3200);
  return s;
}

cv::Mat shifted(const cv::Mat& m, cv::Point off) {
  cv::Mat out = cv::Mat::zeros(m.size(), m.type());
  for (int y = 0; y < m.rows; ++y)
    for (int x = 0; x < m.cols; ++x) {
      const int sx = x - off.x, sy = y - off.y;
      if (sx >= 0 && sy >= 0 && sx < m.cols && sy < m.rows)
        std::memcpy(out.ptr(y) + x * m.elemSize(), m.ptr(sy) + sx * m.elemSize(), m.elemSize());
    }
  return out;
}

cv::Point2d centroid(const cv::Mat& mask) {
  const cv::Moments mo = cv::moments(mask, true);
  return {mo.m10 / mo.m00, mo.m01 / mo.m00};
}

bool same_mat(const cv::Mat& a, const cv::Mat& b) {
  return a.size() == b.size() && a.type() == b.type() && cv::norm(a, b, cv::NORM_INF) == 0;
}

std::unique_ptr<vision::OpticalFlow> flow() {
  return vision::make_optical_flow({});
}

// Base: a rubber ball on a plain background; donor: a wooden cube on texture.
std::vector<MultiSource> two_sources() {
  return {make_source(0, Split::kTrain, {"ball", "rubber", false, false}, 0.020),
          make_source(1, Split::kTrain, {"cube", "wood", true, true}, 0.030)};
}

TEST(MultiCollision, PastesDonorPixelsKeepingItsMotion) {
  const auto src = two_sources();
  const cv::Point off(3, -2);
  const int kp = 20;
  const MultiSequence m = compose_multi_sequence(src, 0, {1}, {kp}, {off}, MultiOptions{});
  ASSERT_EQ(m.impacts.size(), 2u);
  ASSERT_EQ(m.crop.size(), static_cast<size_t>(kFrames));
  const MultiSource &b = src[0], &d = src[1];
  int pasted_frames = 0;
  for (int k = 0; k < kFrames; ++k) {
    const int j = kCollisionFrame + (k - kp);  // equal rates: donor frame shown at base frame k
    // Pasted: donor frames within patch_half_span_s (0.1 s) of its collision.
    const bool shown = j >= 0 && j < kFrames && std::abs(d.t_video_s[j] - d.t_collision_s) <= 0.1;
    const cv::Mat dm = shown ? shifted(d.crop_mask[j], off) : cv::Mat::zeros(kCrop, kCrop, CV_8UC1);
    const cv::Mat di = shown ? shifted(d.crop[j], off) : cv::Mat();
    int mismatches = 0;
    for (int y = 0; y < kCrop; ++y)
      for (int x = 0; x < kCrop; ++x) {
        const cv::Vec3b want =
            dm.at<uint8_t>(y, x) ? di.at<cv::Vec3b>(y, x) : b.crop[k].at<cv::Vec3b>(y, x);
        mismatches += m.crop[k].at<cv::Vec3b>(y, x) != want;
      }
    EXPECT_EQ(mismatches, 0) << "frame " << k;
    EXPECT_TRUE(same_mat(m.object_mask[1][k], dm)) << "frame " << k;
    // The base object keeps only the pixels the donor does not cover.
    cv::Mat base_visible = b.crop_mask[k].clone();
    base_visible.setTo(0, dm);
    EXPECT_TRUE(same_mat(m.object_mask[0][k], base_visible)) << "frame " << k;
    pasted_frames += shown;
  }
  // Donor frames 16..60 (collision at 36.33, 24 frames after it; base frame 0 shows frame 16).
  EXPECT_EQ(pasted_frames, 45);
  // Motion timing: the donor's centroid Δ frames after its collision shows up
  // Δ frames after T_patch, moved by the offset.
  for (int delta = -6; delta <= 6; ++delta) {
    const cv::Point2d got = centroid(m.object_mask[1][kp + delta]);
    const cv::Point2d want = centroid(d.crop_mask[kCollisionFrame + delta]) + cv::Point2d(off);
    EXPECT_NEAR(got.x, want.x, 1e-9);
    EXPECT_NEAR(got.y, want.y, 1e-9);
  }
  const double t_patch = b.t_video_s[kp] + (d.t_collision_s - d.t_video_s[kCollisionFrame]);
  EXPECT_NEAR(m.impacts[1].t_video_collision_s, t_patch, 1e-9);
  EXPECT_EQ(m.impacts[1].collision_frame, kp);
  EXPECT_NEAR(m.impacts[1].t_onset_s - t_patch, d.onsets_s[0] - d.t_collision_s, 1e-9);
}

TEST(MultiCollision, DonorAudioOverwritesApartAndAddsWhenOverlapping) {
  const auto src = two_sources();
  const MultiSource &b = src[0], &d = src[1];
  for (const int kp : {8, kCollisionFrame + 2}) {
    const MultiSequence m =
        compose_multi_sequence(src, 0, {1}, {kp}, {cv::Point{}}, MultiOptions{});
    // The donor's clip keeps its delay after its (pasted) collision.
    const double t_patch = b.t_video_s[kp] + (d.t_collision_s - d.t_video_s[kCollisionFrame]);
    const int64_t first =
        std::llround((t_patch + (d.a_impact_t0_s - d.t_collision_s) - b.audio_t0_s) * kRate);
    EXPECT_EQ(m.impacts[1].a_impact_first_sample, first);
    const int64_t base_first = std::llround((b.a_impact_t0_s - b.audio_t0_s) * kRate);
    const bool overlap = first < base_first + 3200 && base_first < first + 3200;
    EXPECT_EQ(overlap, kp != 8) << "fixture: kp 8 is far from the base impact, kp 38 close";
    EXPECT_EQ(m.impacts[1].overlapped, overlap);
    ASSERT_EQ(m.audio.size(), b.audio.size());
    for (int64_t n = 0; n < static_cast<int64_t>(b.audio.size()); ++n) {
      float want = b.audio[n];
      if (n >= first && n < first + 3200)
        want = overlap ? want + d.a_impact[n - first] : d.a_impact[n - first];
      ASSERT_FLOAT_EQ(m.audio[n], want) << "sample " << n << " kp " << kp;
    }
    // The donor's click peak lands where its onset maps to.
    const int64_t onset =
        std::llround((t_patch + (d.onsets_s[0] - d.t_collision_s) - b.audio_t0_s) * kRate);
    EXPECT_NEAR(m.impacts[1].t_onset_s, b.audio_t0_s + static_cast<double>(onset) / kRate,
                1.0 / kRate);
    if (!overlap) {
      EXPECT_GT(std::abs(m.audio[onset + 6]), 0.2f);
    }
  }
}

TEST(MultiCollision, RejectsDonorsOfAnotherSplit) {
  auto src = two_sources();
  src[1].split = Split::kTest;
  EXPECT_THROW(compose_multi_sequence(src, 0, {1}, {20}, {cv::Point{}}, MultiOptions{}), Error);
  EXPECT_TRUE(donor_candidates(src, 0, {}, DonorLook::kDifferent).empty());
}

std::vector<MultiSource> library() {
  const std::vector<Look> looks = {
      {"ball", "rubber", false, false}, {"ball", "rubber", false, true},
      {"cube", "wood", true, false},    {"plank", "wood", true, true},
      {"bottle", "glass", false, true}, {"jar", "glass", true, false},
      {"can", "metal", false, false}};
  std::vector<MultiSource> src;
  for (size_t i = 0; i < looks.size(); ++i)
    src.push_back(make_source(static_cast<int>(i), Split::kTrain, looks[i], 0.015 + 0.004 * i));
  // A test-split sequence for every look: never to be mixed with the train ones.
  for (size_t i = 0; i < looks.size(); ++i)
    src.push_back(make_source(static_cast<int>(i + looks.size()), Split::kTest, looks[i], 0.02));
  return src;
}

TEST(MultiCollision, ThreeCollisionSequencesAndValidPairMasks) {
  const auto src = library();
  MultiOptions o;
  o.seed = 5;
  o.pair_count = 60;
  o.three_share = 1.0;
  o.similar_share = 0.0;
  o.keep_sequences = true;
  o.min_collision_gap_s = 0.02;
  auto f = flow();
  const MultiPairSet set = synthesize_multi_pairs(src, Split::kTrain, o, *f);
  ASSERT_EQ(set.pairs.size(), 60u);
  ASSERT_FALSE(set.sequences.empty());
  for (const MultiSequence& m : set.sequences) {
    ASSERT_EQ(m.impacts.size(), 3u);
    std::set<std::string> objects;
    for (const auto& im : m.impacts) objects.insert(im.object);
    EXPECT_EQ(objects.size(), 3u) << "different-looking donors show other objects";
    // Every impact's click is in the merged audio at its onset.
    for (const auto& im : m.impacts) {
      const int64_t on = std::llround((im.t_onset_s - m.audio_t0_s) * kRate);
      float peak = 0;
      for (int n = 0; n < 40; ++n) peak = std::max(peak, std::abs(m.audio[on + n]));
      EXPECT_GT(peak, 0.2f);
    }
  }
  int valid = 0, quiet = 0, other = 0, other_in_sequence = 0;
  for (const MultiPair& p : set.pairs) {
    const MultiSequence& m = set.sequences[p.multi_sequence];
    EXPECT_EQ(p.rgb.size(), cv::Size(kCrop, kCrop));
    EXPECT_EQ(p.flow.type(), CV_32FC2);
    EXPECT_EQ(p.audio.size(), 3200u);
    EXPECT_GE(p.frame, 1);
    EXPECT_EQ(p.sequence, m.base_sequence);
    EXPECT_TRUE(same_mat(p.rgb, m.crop[p.frame])) << "RGB input stays RGB";
    if (p.kind == PairKind::kValid) {
      ++valid;
      ASSERT_GE(p.impact, 0);
      EXPECT_EQ(p.label, 1);
      EXPECT_GT(cv::countNonZero(p.mask), 0);
      EXPECT_TRUE(same_mat(p.mask, m.object_mask[p.impact][p.frame]));
      for (size_t j = 0; j < m.impacts.size(); ++j)
        if (static_cast<int>(j) != p.impact) {
          EXPECT_EQ(cv::countNonZero(p.mask & m.object_mask[j][p.frame]), 0)
              << "only the pair's object";
        }
      EXPECT_LE(std::abs(p.frame - m.impacts[p.impact].collision_frame), 12);
      EXPECT_EQ(p.audio_sequence, m.impacts[p.impact].sequence);
    } else {
      EXPECT_EQ(p.label, 0);
      EXPECT_EQ(cv::countNonZero(p.mask), 0);
      if (p.kind == PairKind::kQuietAudio) {
        ++quiet;
        float peak = 0;
        for (float a : p.audio) peak = std::max(peak, std::abs(a));
        EXPECT_LT(peak, 0.05f) << "quiet audio holds no click";
      } else {
        ++other;
        if (p.impact >= 0) {
          ++other_in_sequence;
          EXPECT_EQ(cv::countNonZero(m.object_mask[p.impact][p.frame]), 0);
        }
      }
    }
  }
  EXPECT_GT(valid, 0);
  EXPECT_GT(quiet, 0);
  EXPECT_GT(other, 0);
  EXPECT_GT(other_in_sequence, 0) << "frames outside a donor's neighbourhood do not show it";
}

TEST(MultiCollision, SimilarLookingDonorsShareTheMaterial) {
  const auto src = library();
  MultiOptions o;
  o.seed = 9;
  o.pair_count = 40;
  o.similar_share = 1.0;
  auto f = flow();
  const MultiPairSet set = synthesize_multi_pairs(src, Split::kTrain, o, *f);
  ASSERT_EQ(set.pairs.size(), 40u);
  int donors = 0;
  for (const MultiSequence& m : set.sequences) {
    EXPECT_TRUE(m.similar);
    EXPECT_GE(m.impacts.size(), 2u);
    for (size_t i = 1; i < m.impacts.size(); ++i, ++donors)
      EXPECT_EQ(m.impacts[i].material, src[m.base_source].material);
  }
  EXPECT_GT(donors, 0);
}

TEST(MultiCollision, SplitsNeverMixAndSameSeedSameSet) {
  const auto src = library();
  MultiOptions o;
  o.seed = 3;
  o.pair_count = 30;
  auto f = flow();
  for (const Split split : kSplits) {
    const MultiPairSet a = synthesize_multi_pairs(src, split, o, *f);
    ASSERT_EQ(a.pairs.size(), 30u);
    for (const MultiSequence& m : a.sequences)
      for (const auto& im : m.impacts) EXPECT_EQ(src[im.source].split, split);
    for (const MultiPair& p : a.pairs) {
      EXPECT_EQ(src[p.sequence].split, split);
      EXPECT_EQ(src[p.audio_sequence].split, split);
    }
    const MultiPairSet b = synthesize_multi_pairs(src, split, o, *f);
    ASSERT_EQ(b.pairs.size(), a.pairs.size());
    for (size_t i = 0; i < a.pairs.size(); ++i) {
      EXPECT_EQ(a.pairs[i].kind, b.pairs[i].kind);
      EXPECT_EQ(a.pairs[i].frame, b.pairs[i].frame);
      EXPECT_EQ(a.pairs[i].impact, b.pairs[i].impact);
      EXPECT_EQ(a.pairs[i].audio, b.pairs[i].audio);
      EXPECT_TRUE(same_mat(a.pairs[i].rgb, b.pairs[i].rgb));
      EXPECT_TRUE(same_mat(a.pairs[i].mask, b.pairs[i].mask));
    }
  }
  MultiOptions o2 = o;
  o2.seed = 4;
  const MultiPairSet a = synthesize_multi_pairs(src, Split::kTrain, o, *f);
  const MultiPairSet c = synthesize_multi_pairs(src, Split::kTrain, o2, *f);
  bool differs = a.sequences.size() != c.sequences.size();
  for (size_t i = 0; !differs && i < a.sequences.size(); ++i)
    differs = a.sequences[i].base_source != c.sequences[i].base_source ||
              a.sequences[i].impacts.size() != c.sequences[i].impacts.size() ||
              a.sequences[i].impacts.back().source != c.sequences[i].impacts.back().source ||
              a.sequences[i].impacts.back().collision_frame !=
                  c.sequences[i].impacts.back().collision_frame;
  EXPECT_TRUE(differs) << "another seed draws another set";
}

TEST(MultiCollision, TooFewSequencesGiveNoPairs) {
  auto src = two_sources();
  src[1].split = Split::kTest;
  MultiOptions o;
  o.pair_count = 10;
  auto f = flow();
  EXPECT_TRUE(synthesize_multi_pairs(src, Split::kTrain, o, *f).pairs.empty());
}

}  // namespace
}  // namespace fbd::dataset
