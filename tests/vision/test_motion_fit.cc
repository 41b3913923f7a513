// The fits behind both stages, on exact samples (no images).
#include <gtest/gtest.h>

#include <cmath>

#include "fbd/core/error.h"
#include "fbd/vision/motion_fit.h"

namespace fbd::vision {
namespace {

// k samples each side of a bounce at t_c under acceleration g (px/s²): in at
// v_in, out at v_out, sampled every period from the first frame after t_c.
SplitSamples bounce_samples(double t_c, double period, int k, cv::Point2d v_in, cv::Point2d v_out,
                            double g) {
  SplitSamples s;
  const double first_after = std::ceil(t_c / period) * period;
  auto at = [&](double t) {
    const double d = t - t_c;
    return cv::Point2d(100, 100) + (d < 0 ? v_in : v_out) * d + cv::Point2d(0, 0.5 * g * d * d);
  };
  for (int i = 1; i <= k; ++i) {
    const double tb = first_after - i * period;
    s.tb.push_back(tb), s.pb.push_back(at(tb));
    const double ta = first_after + (i - 1) * period;
    s.ta.push_back(ta), s.pa.push_back(at(ta));
  }
  return s;
}

TEST(MotionFitTest, SharedAccelerationMeetsExactlyUnderGravityAt30Fps) {
  // A ball falling at 3 m/s filmed at 30 fps, ~300 px/m: g bends each side
  // by several pixels over three frames.
  const double period = 1.0 / 30, t_c = 0.4123, g = 9.81 * 300;
  const SplitSamples s = bounce_samples(t_c, period, 3, {20, 900}, {20, -650}, g);
  const double lo = s.tb.front() - period, hi = s.ta.front() + period;
  const Meeting shared = meet(s, FitModel::kShared, lo, hi, period);
  const Meeting linear = meet(s, FitModel::kLinear, lo, hi, period);
  ASSERT_TRUE(shared.ok && linear.ok);
  EXPECT_NEAR(shared.tau, t_c, 1e-6);
  EXPECT_LT(shared.miss_px, 1e-6);
  EXPECT_LT(shared.residual_px, 1e-6);
  EXPECT_NEAR(shared.speed_change_px_s, cv::norm(cv::Point2d(0, 1550)), 1e-3);
  // Lines through a parabola miss by about a millisecond here.
  EXPECT_GT(std::abs(linear.tau - t_c), 0.5e-3);
}

TEST(MotionFitTest, IncomingPathNearTheTopOfAHopUsesTheSteadyAcceleration) {
  // Three frames at 30 fps around the top of a low hop: far from a line, and
  // too few for a free parabola to average out noise. With the acceleration
  // known the path is exact; without it the fit falls back to the line.
  const double period = 1.0 / 30, g = 3000;
  std::vector<double> tau;
  std::vector<cv::Point2d> p;
  auto at = [&](double t) { return cv::Point2d(50 + 20 * t, 80 - 100 * t + 0.5 * g * t * t); };
  for (int i = 0; i < 3; ++i) tau.push_back(-i * period), p.push_back(at(tau.back()));
  Path known, guessed, line;
  ASSERT_TRUE(fit_path_with_acceleration(tau, p, {0, g}, &known));
  for (double t : {0.0, 0.02, 0.04}) EXPECT_LT(cv::norm(known.at(t) - at(t)), 1e-6) << t;
  ASSERT_TRUE(fit_incoming_path(tau, p, {0, g}, &guessed));
  EXPECT_NEAR(guessed.y[2], 0.5 * g, 1e-9);
  ASSERT_TRUE(fit_incoming_path(tau, p, {0, 0}, &line));
  EXPECT_EQ(line.y[2], 0.0);
  EXPECT_GT(cv::norm(line.at(0.04) - at(0.04)), 1.0);
  // A wrong acceleration loses to the line on a straight path.
  std::vector<cv::Point2d> straight;
  for (double t : tau) straight.emplace_back(50 + 20 * t, 80 + 300 * t);
  ASSERT_TRUE(fit_incoming_path(tau, straight, {0, g}, &guessed));
  EXPECT_EQ(guessed.y[2], 0.0);
  EXPECT_FALSE(fit_path_with_acceleration({0.0}, {cv::Point2d(1, 1)}, {0, g}, &known));
}

TEST(MotionFitTest, AllModelsAgreeOnStraightPaths) {
  const double period = 1.0 / 240, t_c = 0.0513;
  const SplitSamples s = bounce_samples(t_c, period, 3, {60, 900}, {60, -650}, 0.0);
  for (FitModel model : {FitModel::kLinear, FitModel::kQuadratic, FitModel::kShared}) {
    const Meeting m = meet(s, model, s.tb.front() - period, s.ta.front() + period, period);
    ASSERT_TRUE(m.ok) << to_string(model);
    EXPECT_NEAR(m.tau, t_c, 1e-6) << to_string(model);
  }
}

TEST(MotionFitTest, ParallelMotionsHaveNoSpeedChange) {
  // No contact: the shared fit still answers, but reports no velocity jump,
  // which is what the stages test before trusting the time.
  const double period = 1.0 / 240;
  const SplitSamples s = bounce_samples(0.05, period, 3, {60, 900}, {60, 900}, 3000.0);
  const Meeting m = meet(s, FitModel::kShared, 0, 0, period);
  if (m.ok) {
    EXPECT_LT(m.speed_change_px_s, 1e-3);
  }
}

TEST(MotionFitTest, TooFewSamplesAreNotFitted) {
  SplitSamples s;
  s.tb = {0.0, -0.01};
  s.pb = {{0, 0}, {0, -1}};
  s.ta = {0.01};
  s.pa = {{0, 0.5}};
  EXPECT_FALSE(meet(s, FitModel::kShared, -0.01, 0.02, 0.01).ok);
  EXPECT_FALSE(meet(s, FitModel::kLinear, -0.01, 0.02, 0.01).ok);
}

TEST(MotionFitTest, ModelNamesRoundTrip) {
  for (FitModel model :
       {FitModel::kAuto, FitModel::kLinear, FitModel::kQuadratic, FitModel::kShared})
    EXPECT_EQ(parse_fit_model(to_string(model)), model);
  EXPECT_THROW(parse_fit_model("cubic"), Error);
}

}  // namespace
}  // namespace fbd::vision
