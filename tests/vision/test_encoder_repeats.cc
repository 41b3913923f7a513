// Frames in which an encoder copied the object from the frame before: found
// by their bit-identical pixels, left out of the contact timing while the
// freeze is short and new pixels follow, kept where the body rests.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "fbd/vision/encoder_repeats.h"
#include "fbd/vision/video_events.h"
#include "synthetic_clip.h"

namespace fbd::vision {
namespace {

using testing::make_synthetic_clip;
using testing::SyntheticMotion;

// What H.264's skipped macroblocks do to a slow body: frames [first, last]
// show the object's surroundings exactly as frame first − 1 did.
void freeze(std::vector<ObjectFrame>& frames, size_t first, size_t last) {
  for (size_t k = first; k <= last; ++k) {
    frames[k].bgr = frames[first - 1].bgr.clone();
    frames[k].mask = frames[first - 1].mask.clone();
  }
}

TEST(EncoderRepeats, OnlyBitIdenticalSurroundingsAreCopies) {
  SyntheticMotion m;
  m.frames = 12;
  m.noise_dn = 1.0;
  std::vector<ObjectFrame> frames = make_synthetic_clip(m);
  EXPECT_EQ(copied_frames(frames), std::vector<bool>(12, false)) << "noise changes every frame";
  freeze(frames, 4, 6);
  // One level in one channel of one pixel next to the object is new pixels.
  const cv::Rect box = object_bbox(frames[8]);
  freeze(frames, 8, 8);
  frames[8].bgr.at<cv::Vec3b>(box.y, box.x - 1)[1] ^= 1;
  const std::vector<bool> copied = copied_frames(frames);
  for (size_t k = 0; k < frames.size(); ++k) EXPECT_EQ(copied[k], k >= 4 && k <= 6) << k;
  // Far from the object the frame may change as it likes.
  freeze(frames, 10, 10);
  frames[10].bgr.at<cv::Vec3b>(0, 0)[0] ^= 1;
  EXPECT_TRUE(copied_frames(frames)[10]);
}

std::vector<bool> in_view(const std::vector<ObjectFrame>& frames) {
  std::vector<bool> valid;
  for (const ObjectFrame& f : frames) valid.push_back(object_in_view(f));
  return valid;
}

TEST(EncoderRepeats, AShortFreezeIsLeftOutAndARestIsKept) {
  SyntheticMotion m;
  m.frames = 30;
  m.noise_dn = 1.0;
  std::vector<ObjectFrame> frames = make_synthetic_clip(m);
  freeze(frames, 5, 8);    // four copies, new pixels after: a freeze
  freeze(frames, 12, 22);  // eleven: longer than max_run, a rest
  freeze(frames, 26, 29);  // to the last frame: nothing says it moved on
  const std::vector<bool> frozen = frozen_frames(frames, in_view(frames));
  for (size_t k = 0; k < frames.size(); ++k) EXPECT_EQ(frozen[k], k >= 5 && k <= 8) << k;
  RepeatOptions off;
  off.max_run = 0;
  EXPECT_EQ(frozen_frames(frames, in_view(frames), off), std::vector<bool>(30, false));

  // A body that has stopped dead: the encoder copies it between the frames
  // where noise makes it code the block again. Nothing moved before those
  // copies, so they are the rest they show.
  SyntheticMotion stop = m;
  stop.rests = true;
  stop.t_contact_s = 0.03;  // about frame 7
  std::vector<ObjectFrame> resting = make_synthetic_clip(stop);
  freeze(resting, 14, 17);
  freeze(resting, 20, 22);
  EXPECT_EQ(frozen_frames(resting, in_view(resting)), std::vector<bool>(30, false));
  // Copied from the frame after the contact on: it moved only before.
  std::vector<ObjectFrame> stopping = make_synthetic_clip(stop);
  freeze(stopping, 8, 11);
  EXPECT_EQ(frozen_frames(stopping, in_view(stopping)), std::vector<bool>(30, false));
  // The same copies while it still moves are a freeze.
  std::vector<ObjectFrame> moving = make_synthetic_clip(m);
  freeze(moving, 14, 17);
  EXPECT_TRUE(frozen_frames(moving, in_view(moving))[15]);
}

TEST(EncoderRepeats, AFreezeAtTheContactNoLongerPullsItEarly) {
  // A far ball at 240 fps, 0.5 px a frame in and 0.35 out: the encoder
  // holds it for the four frames after the last one before the contact.
  // Read as positions, the ball stands still there and the motions meet
  // near that frame, half a frame early.
  SyntheticMotion m;
  m.frames = 40;
  m.t_contact_s = 0.0813;  // between frames 19 and 20
  m.v_in_px_s = {10, 120};
  m.v_out_px_s = {10, -84};
  m.spin_rad_s = 0.5;
  m.noise_dn = 0.8;
  std::vector<ObjectFrame> frames = make_synthetic_clip(m);
  freeze(frames, 20, 23);
  VideoEventOptions o;
  o.fine.track = TrackSource::kCentroid;
  const VideoEventResult left_out = detect_video_events(frames, o);
  ASSERT_TRUE(left_out.found()) << left_out.reason;
  EXPECT_EQ(left_out.copied_frames, (std::vector<int>{20, 21, 22, 23}));
  const double error_ms = 1e3 * (left_out.events[0].t_video_s - m.t_contact_s);
  EXPECT_LT(std::abs(error_ms), 1.0);
  // Events still number the caller's frames.
  EXPECT_LE(frames[left_out.events[0].frame_before].t_s, m.t_contact_s + 1e-3);
  EXPECT_GE(frames[left_out.events[0].frame_after].t_s, m.t_contact_s - 1e-3);

  o.repeats.max_run = 0;
  const VideoEventResult read_as_positions = detect_video_events(frames, o);
  EXPECT_TRUE(read_as_positions.copied_frames.empty());
  ASSERT_TRUE(read_as_positions.found()) << read_as_positions.reason;
  const double frozen_ms = 1e3 * (read_as_positions.events[0].t_video_s - m.t_contact_s);
  std::printf("contact error: %.3f ms with the copies left out, %.3f ms with them\n", error_ms,
              frozen_ms);
  EXPECT_LT(frozen_ms, -1.5) << "the freeze pulls the contact early";
}

}  // namespace
}  // namespace fbd::vision
