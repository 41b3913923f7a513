// Flow backends behind one interface and the CSRT tracker helper (RAFT's
// TorchScript loading path: test_raft_flow.cc).
#include <gtest/gtest.h>

#include <cmath>

#include "fbd/core/error.h"
#include "fbd/vision/optical_flow.h"
#include "fbd/vision/video_events.h"
#include "synthetic_clip.h"

namespace fbd::vision {
namespace {

using testing::make_synthetic_clip;
using testing::SyntheticMotion;

// Median flow over the disc of frame a: should be the disc's displacement.
cv::Point2d disc_flow(OpticalFlow& flow, const ObjectFrame& a, const ObjectFrame& b) {
  const cv::Rect roi(40, 30, 112, 100);
  const cv::Mat f = flow.compute_roi(a.bgr, b.bgr, roi);
  std::vector<double> fx, fy;
  for (int y = 0; y < roi.height; ++y)
    for (int x = 0; x < roi.width; ++x)
      if (a.mask.at<uchar>(y + roi.y, x + roi.x)) {
        fx.push_back(f.at<cv::Vec2f>(y, x)[0]);
        fy.push_back(f.at<cv::Vec2f>(y, x)[1]);
      }
  if (fx.empty()) return {1e9, 1e9};
  std::nth_element(fx.begin(), fx.begin() + fx.size() / 2, fx.end());
  std::nth_element(fy.begin(), fy.begin() + fy.size() / 2, fy.end());
  return {fx[fx.size() / 2], fy[fy.size() / 2]};
}

TEST(FlowBackendsTest, OpenCvBackendsRecoverTheDiscMotion) {
  SyntheticMotion m;
  m.spin_rad_s = 0;
  m.t_contact_s = 0.0513;  // after frames 5 and 6
  const auto frames = make_synthetic_clip(m);
  const cv::Point2d truth = disc_centre(m, frames[6].t_s) - disc_centre(m, frames[5].t_s);
  // RLOF is left out of the accuracy check: with OpenCV 4.6's defaults its
  // sparse-to-dense step returns near-zero flow on this small disc.
  for (const std::string name : {"dis", "farneback", "deepflow", "dualtvl1"}) {
    FlowOptions o;
    o.backend = parse_flow_backend(name);
    auto flow = make_optical_flow(o);
    EXPECT_EQ(to_string(flow->backend()), name);
    const cv::Point2d got = disc_flow(*flow, frames[5], frames[6]);
    EXPECT_NEAR(got.x, truth.x, 0.5) << name;
    EXPECT_NEAR(got.y, truth.y, 0.5) << name;
  }
}

// A flow is a function of its two frames: one backend object serves every
// window of every clip (the builder's workers, the measuring command), so
// what it computed before must not steer what it computes next.
TEST(FlowBackendsTest, AFlowDoesNotDependOnTheFlowsComputedBefore) {
  SyntheticMotion m;
  const auto frames = make_synthetic_clip(m);
  SyntheticMotion other;
  other.spin_rad_s = 0;
  other.t_contact_s = 0.02;
  const auto before = make_synthetic_clip(other);
  // Crops of a few dozen pixels, as the fine stage asks for around an object.
  const cv::Rect roi(60, 40, 58, 48);
  for (const std::string name : {"dis", "farneback", "deepflow", "dualtvl1"}) {
    FlowOptions o;
    o.backend = parse_flow_backend(name);
    const cv::Mat fresh = make_optical_flow(o)->compute_roi(frames[5].bgr, frames[6].bgr, roi);
    auto used = make_optical_flow(o);
    for (size_t k = 1; k < 4; ++k)
      used->compute_roi(before[k - 1].bgr, before[k].bgr, cv::Rect(50, 35, 43, 45));
    used->compute(frames[2].bgr, frames[3].bgr);  // and a whole frame
    const cv::Mat again = used->compute_roi(frames[5].bgr, frames[6].bgr, roi);
    ASSERT_EQ(again.size(), fresh.size()) << name;
    EXPECT_EQ(cv::norm(again, fresh, cv::NORM_INF), 0.0) << name;
  }
}

TEST(FlowBackendsTest, RlofRunsOnARoi) {
  SyntheticMotion m;
  const auto frames = make_synthetic_clip(m);
  FlowOptions o;
  o.backend = FlowBackend::kRlof;
  const cv::Mat f =
      make_optical_flow(o)->compute_roi(frames[5].bgr, frames[6].bgr, cv::Rect(40, 30, 112, 100));
  EXPECT_EQ(f.type(), CV_32FC2);
  EXPECT_EQ(f.size(), cv::Size(112, 100));
}

// Farneback is coarser than DIS here (measured ~1.0 ms against ~0.1 ms).
TEST(FlowBackendsTest, FarnebackTimesTheContactWithinAFrameQuarter) {
  SyntheticMotion m;
  m.t_contact_s = 0.0513;
  const auto frames = make_synthetic_clip(m);
  VideoEventOptions o;
  o.flow.backend = FlowBackend::kFarneback;
  o.fine.track = TrackSource::kFlow;
  const VideoEventResult r = detect_video_events(frames, o);
  ASSERT_TRUE(r.found()) << r.reason;
  EXPECT_EQ(r.events[0].flow_backend, FlowBackend::kFarneback);
  EXPECT_LT(std::abs(r.events[0].t_video_s - m.t_contact_s), 1.2e-3);
}

TEST(FlowBackendsTest, UnknownNamesAreInputErrors) {
  EXPECT_THROW(parse_flow_backend("lucas"), Error);
  FlowOptions o;
  o.dis_preset = "slowest";
  EXPECT_THROW(make_optical_flow(o), Error);
}

TEST(TrackerTest, CsrtFollowsTheDiscBothWays) {
  SyntheticMotion m;
  m.t_contact_s = 0.0513;
  m.noise_dn = 2;
  const auto frames = make_synthetic_clip(m);
  std::vector<cv::Mat> images;
  for (const auto& f : frames) images.push_back(f.bgr);
  const size_t start = 10;
  const auto boxes = track_object(images, start, cv::boundingRect(frames[start].mask));
  ASSERT_EQ(boxes.size(), frames.size());
  for (size_t k = 0; k < frames.size(); ++k) {
    ASSERT_FALSE(boxes[k].empty()) << "lost at frame " << k;
    const cv::Point2d c(boxes[k].x + 0.5 * boxes[k].width, boxes[k].y + 0.5 * boxes[k].height);
    EXPECT_LT(cv::norm(c - disc_centre(m, frames[k].t_s)), 3.0) << "frame " << k;
  }
  EXPECT_THROW(track_object(images, 0, cv::Rect()), Error);
}

}  // namespace
}  // namespace fbd::vision
