// The whole stage on drawn clips with exact contact times. Bounds are the
// errors measured on these clips (see docs/video-events.md) with headroom.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <utility>
#include <vector>

#include "fbd/core/error.h"
#include "fbd/vision/video_events.h"
#include "synthetic_clip.h"

namespace fbd::vision {
namespace {

using testing::make_synthetic_clip;
using testing::SyntheticMotion;

double error_ms(const VideoEventResult& r, double t_true_s) {
  EXPECT_TRUE(r.found()) << r.reason;
  if (!r.found()) return 1e9;
  return 1e3 * (r.events.front().t_video_s - t_true_s);
}

// The two ways of following the object: its mask centroid with the shared
// fit (the default), and per-pixel flow with lines (the study's way).
std::vector<std::pair<std::string, VideoEventOptions>> trackers() {
  VideoEventOptions centroid, flow;
  centroid.fine.track = TrackSource::kCentroid;
  flow.fine.track = TrackSource::kFlow;
  return {{"centroid", centroid}, {"flow", flow}};
}

TEST(VideoEventsTest, LinearBounceAt240FpsIsSubMillisecond) {
  SyntheticMotion m;
  m.t_contact_s = 0.0513;
  const auto frames = make_synthetic_clip(m);
  for (const auto& [name, o] : trackers()) {
    const VideoEventResult r = detect_video_events(frames, o);
    ASSERT_EQ(r.events.size(), 1u) << name << ": " << r.reason;
    const VideoEvent& ev = r.events[0];
    EXPECT_LE(frames[ev.frame_before].t_s, m.t_contact_s) << name;
    EXPECT_GT(frames[ev.frame_after].t_s, m.t_contact_s) << name;
    EXPECT_LT(std::abs(error_ms(r, m.t_contact_s)), 0.15) << name;
    EXPECT_EQ(ev.flow_backend, FlowBackend::kDis);
    EXPECT_EQ(ev.quality, EventQuality::kGood) << name;
    EXPECT_GT(ev.uncertainty_s, 0.0) << name;
    EXPECT_LT(ev.uncertainty_s, 0.5e-3) << name;
  }
}

TEST(VideoEventsTest, AShakingCameraIsTakenOutByEachFramesMotionToTheReference) {
  // A hand-held phone: every frame shifted by a smooth shake of a few pixels
  // (more than a far object moves a frame). Each frame's motion to the reference
  // (what the segmenter's stabilisation gives) puts the positions back where
  // a still camera would have seen them, on both tracks.
  SyntheticMotion m;  // a far ball at 60 fps: 0.6 px a frame in, 0.4 out
  m.fps = 60;
  m.frames = 24;
  m.t_contact_s = 0.2013;
  m.v_in_px_s = {6, 36};
  m.v_out_px_s = {6, -24};
  m.noise_dn = 1.0;
  auto frames = make_synthetic_clip(m);
  std::vector<ObjectFrame> unknown = frames;
  for (size_t k = 0; k < frames.size(); ++k) {
    const double phase = static_cast<double>(k);  // about 3 Hz
    const cv::Matx23d shake(1, 0, 2.5 * std::sin(0.33 * phase), 0, 1,
                            2.0 * std::cos(0.29 * phase + 1.0));
    cv::warpAffine(frames[k].bgr, frames[k].bgr, shake, frames[k].bgr.size(), cv::INTER_LINEAR,
                   cv::BORDER_REFLECT);
    cv::warpAffine(frames[k].mask, frames[k].mask, shake, frames[k].mask.size(), cv::INTER_NEAREST);
    unknown[k].bgr = frames[k].bgr;
    unknown[k].mask = frames[k].mask;
    frames[k].to_reference = cv::Matx23d(1, 0, -shake(0, 2), 0, 1, -shake(1, 2));
  }
  for (const auto& [name, o] : trackers()) {
    const VideoEventResult r = detect_video_events(frames, o);
    EXPECT_LT(std::abs(error_ms(r, m.t_contact_s)), 0.6) << name;  // of a 16.7 ms frame
    const VideoEventResult shaken = detect_video_events(unknown, o);
    // Measured without it: the shake raises the noise level past the
    // contact's change of motion, and nothing is found.
    EXPECT_FALSE(shaken.found() && std::abs(shaken.events.front().t_video_s - m.t_contact_s) < 1e-3)
        << name;
  }
}

TEST(VideoEventsTest, ContactTimeIsFoundAnywhereBetweenFrames) {
  // Different sub-frame phases of the contact: a detector that snaps to
  // frames or to mid-interval would miss most of them by > 1 ms.
  for (double phase : {0.15, 0.5, 0.85}) {
    SyntheticMotion m;
    m.t_contact_s = (12 + phase) / m.fps;
    const auto frames = make_synthetic_clip(m);
    for (const auto& [name, o] : trackers())
      EXPECT_LT(std::abs(error_ms(detect_video_events(frames, o), m.t_contact_s)), 0.2)
          << name << ", phase " << phase;
  }
}

TEST(VideoEventsTest, ParabolicPathsWithEveryFitModel) {
  SyntheticMotion m;
  m.g_px_s2 = 12000.0;  // strong curvature over the 3 frames on each side
  m.t_contact_s = 0.0521;
  const auto frames = make_synthetic_clip(m);
  for (TrackSource track : {TrackSource::kFlow, TrackSource::kCentroid})
    for (FitModel fit :
         {FitModel::kAuto, FitModel::kLinear, FitModel::kQuadratic, FitModel::kShared}) {
      VideoEventOptions o;
      o.fine.track = track;
      o.fine.fit = fit;
      EXPECT_LT(std::abs(error_ms(detect_video_events(frames, o), m.t_contact_s)), 0.3)
          << to_string(track) << " " << to_string(fit);
    }
}

// A bounce filmed at 30 fps: the disc moves ~8 px per frame, a third of its size.
SyntheticMotion bounce_at_30fps() {
  SyntheticMotion m;
  m.fps = 30;
  m.frames = 12;
  m.t_contact_s = 5.37 / 30;
  m.v_in_px_s = {30, 240};
  m.v_out_px_s = {30, -170};
  m.contact_px = {90, 100};
  return m;
}

TEST(VideoEventsTest, NoisyRotatingDiscAt30Fps) {
  SyntheticMotion m = bounce_at_30fps();
  m.spin_rad_s = 3.0;
  m.noise_dn = 3.0;
  const auto frames = make_synthetic_clip(m);
  for (const auto& [name, o] : trackers())
    EXPECT_LT(std::abs(error_ms(detect_video_events(frames, o), m.t_contact_s)), 1.0) << name;
}

TEST(VideoEventsTest, StopOnContact) {
  SyntheticMotion m;
  m.rests = true;
  m.t_contact_s = 0.0498;
  const auto frames = make_synthetic_clip(m);
  const VideoEventResult r = detect_video_events(frames);
  ASSERT_EQ(r.events.size(), 1u) << r.reason;
  EXPECT_TRUE(r.events[0].rests_after);
  EXPECT_LT(std::abs(error_ms(r, m.t_contact_s)), 0.2);
}

// Dropped at 30 fps: a bounce with little restitution, a low hop, and a
// landing to stay (the settle). The last frames before the settle lie around
// the top of the hop, where three frames are far from a straight line.
struct DropAndSettle {
  double g = 3000, floor_y = 110, v_floor = 700, e = 0.3;
  double t_bounce = 0.3141;
  double t_settle() const { return t_bounce + 2 * e * v_floor / g; }
  cv::Point2d at(double t) const {
    const double x = 60 + 25 * std::min(t, t_settle());
    if (t < t_bounce) {  // falling onto the floor at v_floor
      const double s = t - t_bounce;
      return {x, floor_y + v_floor * s + 0.5 * g * s * s};
    }
    if (t < t_settle()) {
      const double s = t - t_bounce;
      return {x, floor_y - e * v_floor * s + 0.5 * g * s * s};
    }
    return {x, floor_y};
  }
};

SyntheticMotion settle_at_30fps(const DropAndSettle& drop) {
  SyntheticMotion m;
  m.fps = 30;
  m.frames = 20;
  m.centre = [drop](double t) { return drop.at(t); };
  return m;
}

TEST(VideoEventsTest, SettleAfterALowHopAt30Fps) {
  const DropAndSettle drop;
  const auto frames = make_synthetic_clip(settle_at_30fps(drop));
  VideoEventOptions o;
  o.fine.masks_exact = true;
  const VideoEventResult r = detect_video_events(frames, o);
  ASSERT_EQ(r.events.size(), 2u) << r.reason;
  EXPECT_FALSE(r.events[0].rests_after);
  EXPECT_LT(std::abs(1e3 * (r.events[0].t_video_s - drop.t_bounce)), 1.0);
  EXPECT_TRUE(r.events[1].rests_after);
  EXPECT_LT(std::abs(1e3 * (r.events[1].t_video_s - drop.t_settle())), 1.0);
}

TEST(VideoEventsTest, LowHopAt30FpsIsTimedAsABounce) {
  SyntheticMotion m = bounce_at_30fps();
  m.g_px_s2 = 3000;
  m.frames = 14;
  m.v_in_px_s = {30, 500};
  m.v_out_px_s = {30, -110};  // restitution about 0.2
  VideoEventOptions o;
  o.fine.masks_exact = true;
  const VideoEventResult r = detect_video_events(make_synthetic_clip(m), o);
  ASSERT_EQ(r.events.size(), 1u) << r.reason;
  EXPECT_FALSE(r.events[0].rests_after);
  EXPECT_LT(std::abs(error_ms(r, m.t_contact_s)), 1.0);
}

TEST(VideoEventsTest, ADeflectionIntoTheSurfaceIsNotAContact) {
  // The velocity jumps by (250, −250) px/s, so a surface would face up and
  // to the right, and along that normal the disc approached at 636 px/s but
  // loses only 354 of them: it goes on into the surface. A contact stops
  // the approach; a spinning thin body's outline fakes such jumps.
  SyntheticMotion m;
  m.t_contact_s = 0.0513;
  m.v_in_px_s = {0, 900};
  m.v_out_px_s = {250, 650};
  VideoEventOptions o;
  o.fine.track = TrackSource::kCentroid;
  const VideoEventResult r = detect_video_events(make_synthetic_clip(m), o);
  EXPECT_FALSE(r.found()) << "event at " << (r.found() ? r.events[0].t_video_s : 0) << " rests "
                          << (r.found() && r.events[0].rests_after) << " soft "
                          << (r.found() && r.events[0].soft_contact);
  EXPECT_NE(r.reason.find("moving on into the surface"), std::string::npos) << r.reason;
  // A jump that sends the disc back up (a glancing bounce) is a contact.
  m.v_out_px_s = {300, -300};
  EXPECT_LT(std::abs(error_ms(detect_video_events(make_synthetic_clip(m), o), m.t_contact_s)), 0.2);
}

TEST(VideoEventsTest, RollingShutterCorrectionRemovesTheRowDelay) {
  SyntheticMotion m;
  m.readout_s = 0.004;
  m.t_contact_s = 0.0506;
  m.contact_px = {80, 110};  // low in the frame: ~3 ms of row delay
  const auto frames = make_synthetic_clip(m);
  for (const auto& [name, plain] : trackers()) {
    VideoEventOptions corrected = plain;
    corrected.fine.readout_s = m.readout_s;
    const double err_plain = error_ms(detect_video_events(frames, plain), m.t_contact_s);
    const double err_corr = error_ms(detect_video_events(frames, corrected), m.t_contact_s);
    EXPECT_GT(std::abs(err_plain), 2.0) << name;  // uncorrected: the row delay shows
    EXPECT_LT(std::abs(err_corr), 0.2) << name;
  }
}

TEST(VideoEventsTest, VariableFrameRateUsesRealTimestamps) {
  SyntheticMotion m;
  m.fps = 120;
  m.jitter_s = 0.002;  // ±24 % of a period
  m.t_contact_s = 0.1017;
  const auto frames = make_synthetic_clip(m);
  for (const auto& [name, o] : trackers())
    EXPECT_LT(std::abs(error_ms(detect_video_events(frames, o), m.t_contact_s)), 0.4) << name;
}

TEST(VideoEventsTest, TwoBouncesGiveTwoEvents) {
  // Under gravity the disc comes back to the floor 2·v/g after the first
  // bounce; the frames after the apex come from the second bounce's motion.
  SyntheticMotion a;
  a.frames = 60;
  a.g_px_s2 = 10000;
  a.t_contact_s = 0.0413;
  const double flight_s = 2 * 650.0 / a.g_px_s2;
  SyntheticMotion b = a;
  b.t_contact_s = a.t_contact_s + flight_s;
  b.contact_px = a.contact_px + cv::Point2d(a.v_out_px_s.x * flight_s, 0);
  b.v_in_px_s = {a.v_out_px_s.x, 650};
  b.v_out_px_s = {a.v_out_px_s.x, -450};
  auto frames = make_synthetic_clip(a);
  const auto second = make_synthetic_clip(b);
  for (size_t k = 0; k < frames.size(); ++k)
    if (frames[k].t_s > a.t_contact_s + 0.5 * flight_s) frames[k] = second[k];
  const VideoEventResult r = detect_video_events(frames);
  ASSERT_EQ(r.events.size(), 2u) << r.reason;
  EXPECT_LT(std::abs(1e3 * (r.events[0].t_video_s - a.t_contact_s)), 0.3);
  EXPECT_LT(std::abs(1e3 * (r.events[1].t_video_s - b.t_contact_s)), 0.3);
}

TEST(VideoEventsTest, StillObjectIsNoEvent) {
  SyntheticMotion m;
  m.moves = false;
  const VideoEventResult r = detect_video_events(make_synthetic_clip(m));
  EXPECT_FALSE(r.found());
  EXPECT_NE(r.reason.find("does not move"), std::string::npos) << r.reason;
}

TEST(VideoEventsTest, OnlyOneFrameAfterContactIsNoEvent) {
  SyntheticMotion m;
  m.frames = 14;
  m.t_contact_s = 12.4 / m.fps;  // frame 13 is the only one after
  const VideoEventResult r = detect_video_events(make_synthetic_clip(m));
  EXPECT_FALSE(r.found());
  EXPECT_FALSE(r.reason.empty());
}

TEST(VideoEventsTest, EmptyMasksAreNoEvent) {
  SyntheticMotion m;
  auto frames = make_synthetic_clip(m);
  for (auto& f : frames) f.mask = cv::Mat::zeros(f.bgr.size(), CV_8UC1);
  const VideoEventResult r = detect_video_events(frames);
  EXPECT_FALSE(r.found());
  EXPECT_NE(r.reason.find("too few frames"), std::string::npos) << r.reason;
}

TEST(VideoEventsTest, ObjectLeavingTheFrameIsNoEvent) {
  SyntheticMotion m;
  m.contact_px = {80, 136};  // the disc is cut by the bottom edge at contact
  m.t_contact_s = 0.0513;
  const VideoEventResult r = detect_video_events(make_synthetic_clip(m));
  EXPECT_FALSE(r.found());
  EXPECT_FALSE(r.reason.empty());
}

TEST(VideoEventsTest, SoftContactIsTimedFromItsStart) {
  // The disc stays on the surface for 5 ms (a tennis ball's contact), so at
  // least one frame shows it there. The motions before and after meet
  // e·D/(1+e) ≈ 2 ms into the contact; the sound starts at its beginning.
  for (double phase : {0.2, 0.7}) {
    SyntheticMotion m;
    m.dwell_s = 0.005;
    m.t_contact_s = (12 + phase) / m.fps;
    const auto frames = make_synthetic_clip(m);
    VideoEventOptions plain, dwell;
    dwell.fine.track = TrackSource::kCentroid;
    plain = dwell;
    plain.fine.find_dwell = false;
    const double err_plain = error_ms(detect_video_events(frames, plain), m.t_contact_s);
    const VideoEventResult r = detect_video_events(frames, dwell);
    const double err_dwell = error_ms(r, m.t_contact_s);
    EXPECT_GT(err_plain, 1.0) << "phase " << phase;
    EXPECT_LT(std::abs(err_dwell), 0.5) << "phase " << phase;
    ASSERT_TRUE(r.found());
    EXPECT_TRUE(r.events[0].soft_contact);
  }
}

TEST(VideoEventsTest, HardContactIsNotTakenForSoft) {
  SyntheticMotion m;
  m.t_contact_s = 0.0513;
  m.noise_dn = 3.0;
  VideoEventOptions o;
  o.fine.track = TrackSource::kCentroid;
  const VideoEventResult r = detect_video_events(make_synthetic_clip(m), o);
  ASSERT_TRUE(r.found()) << r.reason;
  EXPECT_FALSE(r.events[0].soft_contact);
}

TEST(VideoEventsTest, AutoPicksTheTrackFromMasksAndMotion) {
  SyntheticMotion m;
  m.t_contact_s = 0.0513;
  auto frames = make_synthetic_clip(m);
  auto track_of = [](const std::vector<ObjectFrame>& f, const VideoEventOptions& o) {
    const VideoEventResult r = detect_video_events(f, o);
    EXPECT_TRUE(r.found()) << r.reason;
    return r.found() ? r.events[0].track : TrackSource::kAuto;
  };
  VideoEventOptions automatic, exact, unregistered;
  exact.fine.masks_exact = true;
  unregistered.refine_positions = false;
  // The disc's image registers in every frame: its registered positions.
  EXPECT_EQ(track_of(frames, automatic), TrackSource::kCentroid);
  // Mask centroids alone, ~4 px per frame against a 28 px disc: flow can
  // follow it three frames out.
  EXPECT_EQ(track_of(frames, unregistered), TrackSource::kFlow);
  EXPECT_EQ(track_of(frames, exact), TrackSource::kCentroid);
  const VideoEventResult r = detect_video_events(frames, exact);
  ASSERT_TRUE(r.found());
  EXPECT_EQ(r.events[0].fit, FitModel::kShared);  // auto fit: shared on centroids
  // At 30 fps the disc moves more than its radius from the anchor: centroid.
  EXPECT_EQ(track_of(make_synthetic_clip(bounce_at_30fps()), unregistered), TrackSource::kCentroid);
  for (auto& f : frames) {
    f.bbox = cv::boundingRect(f.mask);
    f.mask.release();
  }
  EXPECT_EQ(track_of(frames, exact), TrackSource::kFlow);  // boxes: always flow
  EXPECT_EQ(parse_track_source("centroid"), TrackSource::kCentroid);
  EXPECT_THROW(parse_track_source("kalman"), Error);
}

TEST(VideoEventsTest, BoxesInsteadOfMasks) {
  SyntheticMotion m;
  m.t_contact_s = 0.0513;
  auto frames = make_synthetic_clip(m);
  for (auto& f : frames) {
    f.bbox = cv::boundingRect(f.mask);
    f.mask.release();
  }
  EXPECT_LT(std::abs(error_ms(detect_video_events(frames), m.t_contact_s)), 0.3);
}

TEST(VideoEventsTest, ObjectSampleTimesFollowTheObjectsRow) {
  // 240 fps, 4 ms readout: an object low in the frame is seen ~3 ms after
  // row 0, almost a frame later; the coarse stage must use that time.
  std::vector<ObjectFrame> frames(3);
  for (int k = 0; k < 3; ++k) {
    frames[k].bgr = cv::Mat::zeros(144, 192, CV_8UC3);
    frames[k].t_s = k / 240.0;
  }
  FineOptions o;
  o.readout_s = 0.004;
  o.exposure_s = 0.002;
  const std::vector<cv::Point2d> at = {{50, 108}, {50, 36}, {50, 72}};
  const std::vector<double> t = object_sample_times(frames, at, {true, true, true}, o);
  EXPECT_NEAR(t[0], 0.001 + 0.004 * 108 / 144, 1e-12);
  EXPECT_NEAR(t[1], 1 / 240.0 + 0.001 + 0.004 * 36 / 144, 1e-12);
  // An unseen frame counts as seen mid-frame.
  const std::vector<double> u = object_sample_times(frames, at, {true, false, true}, o);
  EXPECT_NEAR(u[1], 1 / 240.0 + 0.001 + 0.002, 1e-12);
  // A readout longer than the frame gap would reorder frames: fall back.
  o.readout_s = 0.02;
  const std::vector<double> w = object_sample_times(frames, at, {true, true, true}, o);
  EXPECT_NEAR(w[1] - w[0], 1 / 240.0, 1e-12);
}

// A slow disc (0.5 px a frame into the floor at 240 fps) coded as an
// encoder's B-frames would code it: every frame but each fourth is
// predicted from the nearest fourth frames on either side, and those whose
// references hold the contact between them show the disc `pull` of the way
// from where it is towards where the references' interpolation puts it.
struct InterpolatedClip {
  SyntheticMotion motion;
  std::vector<ObjectFrame> frames;
};

InterpolatedClip interpolated_clip(double fps, double pull, double step_px = 0.5) {
  InterpolatedClip c;
  SyntheticMotion& m = c.motion;
  m.fps = fps;
  m.frames = 48;
  m.radius_px = 10;
  m.t_contact_s = 23.4 / fps;
  m.v_in_px_s = {0.2 * step_px * fps, step_px * fps};
  m.v_out_px_s = {0.2 * step_px * fps, -0.7 * step_px * fps};
  m.spin_rad_s = 0;
  const SyntheticMotion path = m;
  const double period = 1.0 / fps;
  m.centre = [path, period, pull](double t) {
    const int k = static_cast<int>(std::lround(t / period));
    const cv::Point2d at = testing::disc_centre(path, t);
    if (k % 4 == 0) return at;
    const double tp = (k - k % 4) * period, tq = tp + 4 * period;
    if (!(tp < path.t_contact_s && path.t_contact_s < tq)) return at;
    const cv::Point2d lerp =
        testing::disc_centre(path, tp) +
        (testing::disc_centre(path, tq) - testing::disc_centre(path, tp)) * ((t - tp) / (tq - tp));
    return at + pull * (lerp - at);
  };
  c.frames = make_synthetic_clip(m);
  std::vector<double> t_s;
  std::vector<bool> bidirectional;
  for (size_t k = 0; k < c.frames.size(); ++k) {
    t_s.push_back(c.frames[k].t_s);
    bidirectional.push_back(k % 4 != 0);
  }
  const std::vector<ReferenceSpan> spans = reference_spans(t_s, bidirectional);
  for (size_t k = 0; k < c.frames.size(); ++k) c.frames[k].references = spans[k];
  return c;
}

TEST(VideoEventsTest, FramesInterpolatedAcrossTheContactAreLeftOut) {
  const InterpolatedClip c = interpolated_clip(240, 0.5);
  VideoEventOptions kept;
  kept.max_interpolated_span_s = 0;
  const double with_them = error_ms(detect_video_events(c.frames, kept), c.motion.t_contact_s);
  const double without = error_ms(detect_video_events(c.frames), c.motion.t_contact_s);
  std::printf("interpolated frames kept: %.3f ms, left out: %.3f ms\n", with_them, without);
  // Pulled towards the references, the frames before the contact lag and
  // the contact comes out late by a quarter of a frame or more.
  EXPECT_GT(with_them, 1.0);
  EXPECT_LT(std::abs(without), 0.5);
  // Where the encoder coded the frames in full, leaving them out costs
  // less than a tenth of a frame (the paths bridge the gap they leave).
  const InterpolatedClip clean = interpolated_clip(240, 0.0);
  const double clean_with =
      error_ms(detect_video_events(clean.frames, kept), clean.motion.t_contact_s);
  const double clean_without =
      error_ms(detect_video_events(clean.frames), clean.motion.t_contact_s);
  std::printf("coded in full: kept %.3f ms, left out %.3f ms\n", clean_with, clean_without);
  EXPECT_LT(std::abs(clean_with), 0.25);
  EXPECT_LT(std::abs(clean_without), 0.25);
}

TEST(VideoEventsTest, InterpolatedFramesStayWhereTheEncoderCodedThem) {
  // At 60 fps a B-frame's references lie 67 ms apart, past
  // max_interpolated_span_s; a body stepping 2 px a frame leaves the
  // encoder an interpolation pixels off, which it codes (past
  // max_interpolated_step_px). Both are timed on every frame.
  for (const auto& [fps, step_px] : {std::pair{60.0, 0.5}, std::pair{240.0, 2.0}}) {
    const InterpolatedClip c = interpolated_clip(fps, 0.5, step_px);
    VideoEventOptions kept;
    kept.max_interpolated_span_s = 0;
    const VideoEventResult a = detect_video_events(c.frames),
                           b = detect_video_events(c.frames, kept);
    ASSERT_TRUE(a.found() && b.found()) << fps << " fps: " << a.reason << " / " << b.reason;
    EXPECT_DOUBLE_EQ(a.events[0].t_video_s, b.events[0].t_video_s) << fps << " fps";
  }
}

TEST(VideoEventsTest, ExactMasksKeepTheInterpolatedFrames) {
  // Exact masks were drawn on the scene, not read from the coded pictures.
  InterpolatedClip c = interpolated_clip(240, 0.0);
  VideoEventOptions exact, exact_kept;
  exact.fine.masks_exact = exact_kept.fine.masks_exact = true;
  exact_kept.max_interpolated_span_s = 0;
  const VideoEventResult a = detect_video_events(c.frames, exact),
                         b = detect_video_events(c.frames, exact_kept);
  ASSERT_TRUE(a.found() && b.found()) << a.reason << " / " << b.reason;
  EXPECT_DOUBLE_EQ(a.events[0].t_video_s, b.events[0].t_video_s);
}

TEST(VideoEventsTest, RejectsFramesOutOfOrder) {
  SyntheticMotion m;
  auto frames = make_synthetic_clip(m);
  std::swap(frames[3], frames[4]);
  EXPECT_THROW(detect_video_events(frames), Error);
}

}  // namespace
}  // namespace fbd::vision
