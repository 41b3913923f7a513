#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include <cmath>

#include "fbd/core/error.h"
#include "fbd/sim/renderer.h"
#include "render_fixture.h"

namespace fbd::sim {
namespace {

using testing::clean_config;
using testing::small_camera;

// A tall thin bar flying sideways without gravity: its left edge is a vertical
// line, so shear and blur are easy to measure.
Trajectory sideways_bar(double speed_mps, double depth_m) {
  ObjectSpec bar;
  bar.name = "bar";
  bar.shape = Shape::kBox;
  bar.size_m = {0.1, 0.8, 0.1};
  bar.restitution = 0.5;
  bar.base_colour = {20, 220, 20};
  bar.accent_colour = {20, 220, 20};
  DropParams p;
  p.ground_y_m = 1.4;
  p.depth_m = depth_m;
  p.x_m = -0.2;
  p.drop_height_m = 1.0;  // centre 0.2 m below the optical axis... well inside the view
  p.release_s = 0.0;
  p.horizontal_speed_mps = speed_mps;
  p.spin_radps = 0.0;
  p.gravity_mps2 = 0.0;
  Rng rng(1);
  return make_drop_trajectory(bar, p, rng);
}

SceneParams plain_scene() {
  SceneParams s;
  s.environment = Environment::kOfficeBuilding;
  s.backdrop_depth_m = 10.0;
  return s;
}

// Leftmost mask column on a row, or -1.
int left_edge(const cv::Mat& mask, int row) {
  const uint8_t* m = mask.ptr<uint8_t>(row);
  for (int u = 0; u < mask.cols; ++u)
    if (m[u]) return u;
  return -1;
}

TEST(SimRenderer, MaskCoversTheVisibleObjectAndBboxMatches) {
  const CameraModel cam(small_camera());
  const Scene scene(plain_scene(), cam);
  DropParams p;
  p.depth_m = 3.0;
  p.drop_height_m = 1.2;
  p.horizontal_speed_mps = 0.0;
  p.spin_radps = 0.0;
  Rng rng(3);
  const ObjectSpec& ball = find_object("basketball");
  const Trajectory traj = make_drop_trajectory(ball, p, rng);
  VideoRenderer renderer(scene, cam, traj, clean_config(), Rng(9));
  const double t = 0.2;
  const RenderedFrame f = renderer.render(t);
  ASSERT_EQ(f.bgr.type(), CV_8UC3);
  ASSERT_EQ(f.mask.type(), CV_8UC1);
  ASSERT_TRUE(f.target_visible);
  EXPECT_EQ(f.bbox, cv::boundingRect(f.mask));
  Eigen::Vector2d c;
  ASSERT_TRUE(cam.project(traj.pose(t + 0.5 * clean_config().exposure_s).position_m, &c));
  EXPECT_TRUE(f.bbox.contains(cv::Point(cvRound(c.x()), cvRound(c.y()))));
  const double diameter_px = cam.focal_px() * ball.size_m.y() / 3.0;
  EXPECT_NEAR(f.bbox.width, diameter_px, 2.0);
  // The object's pixels changed the image; elsewhere it is the background.
  cv::Mat diff;
  cv::absdiff(f.bgr, renderer.background_bgr(), diff);
  cv::Mat changed;
  cv::cvtColor(diff, changed, cv::COLOR_BGR2GRAY);
  EXPECT_GT(cv::countNonZero(changed(f.bbox) > 10), f.bbox.area() / 2);
  cv::Mat outside = changed.clone();
  // Anti-aliased rim pixels (coverage < 0.5) may lie just outside the mask.
  outside(cv::Rect(f.bbox.x - 1, f.bbox.y - 1, f.bbox.width + 2, f.bbox.height + 2)).setTo(0);
  EXPECT_EQ(cv::countNonZero(outside > 10), 0);

  // Off-screen: empty mask, empty bbox.
  p.x_m = 50.0;
  Rng rng2(3);
  VideoRenderer away(scene, cam, make_drop_trajectory(ball, p, rng2), clean_config(), Rng(9));
  const RenderedFrame g = away.render(t);
  EXPECT_FALSE(g.target_visible);
  EXPECT_EQ(cv::countNonZero(g.mask), 0);
  EXPECT_EQ(g.bbox.area(), 0);
}

TEST(SimRenderer, RollingShutterShearsAHorizontallyMovingObject) {
  const double speed = 15.0, depth = 2.0, readout = 0.01;
  for (bool rolling : {true, false}) {
    const CameraModel cam(small_camera(readout));
    const Scene scene(plain_scene(), cam);
    RenderConfig cfg = clean_config();
    cfg.motion_blur = false;
    cfg.rolling_shutter = rolling;
    cfg.band_rows = 1;
    VideoRenderer renderer(scene, cam, sideways_bar(speed, depth), cfg, Rng(1));
    const RenderedFrame f = renderer.render(0.05);
    ASSERT_TRUE(f.target_visible);
    const int top = f.bbox.y + 2, bottom = f.bbox.br().y - 3;
    const int shift = left_edge(f.mask, bottom) - left_edge(f.mask, top);
    const double expected =
        rolling ? cam.focal_px() * speed / depth * readout * (bottom - top) / cam.height_px() : 0.0;
    ASSERT_GT(bottom - top, 40);
    EXPECT_NEAR(shift, expected, 1.01) << "rolling=" << rolling;
    if (rolling) {
      EXPECT_GT(shift, 5);
    }
  }
}

TEST(SimRenderer, MotionBlurWidensTheObjectAlongItsMotion) {
  const double speed = 4.0, depth = 3.0, exposure = 0.004;
  const CameraModel cam(small_camera(0.0));
  const Scene scene(plain_scene(), cam);
  auto extent = [&](bool blur) {
    RenderConfig cfg = clean_config();
    cfg.motion_blur = blur;
    cfg.exposure_s = exposure;
    cfg.exposure_samples = 16;
    VideoRenderer renderer(scene, cam, sideways_bar(speed, depth), cfg, Rng(1));
    const RenderedFrame f = renderer.render(0.05);
    const int row = f.bbox.y + f.bbox.height / 2;
    cv::Mat diff;
    cv::absdiff(f.bgr.row(row), renderer.background_bgr().row(row), diff);
    int lo = -1, hi = -1;
    for (int u = 0; u < diff.cols; ++u) {
      const cv::Vec3b d = diff.at<cv::Vec3b>(0, u);
      if (d[0] + d[1] + d[2] > 6) {
        if (lo < 0) lo = u;
        hi = u;
      }
    }
    return hi - lo + 1;
  };
  const int sharp = extent(false), blurred = extent(true);
  const double smear_px = cam.focal_px() * speed / depth * exposure;  // ~7.4 px
  EXPECT_NEAR(blurred - sharp, smear_px, 1.5);
}

TEST(SimRenderer, SameSeedGivesIdenticalFramesAndNoiseHasTheModelledSpread) {
  const CameraModel cam(small_camera(0.003));
  SceneParams sp = plain_scene();
  sp.lighting.gain = 1.0;
  const Scene scene(sp, cam);
  Rng r(5);
  const Trajectory traj = make_drop_trajectory(find_object("tennis_ball"), DropParams{}, r);
  RenderConfig cfg;
  cfg.noise_follows_light = false;
  VideoRenderer a(scene, cam, traj, cfg, Rng(42)), b(scene, cam, traj, cfg, Rng(42)),
      c(scene, cam, traj, cfg, Rng(43));
  const RenderedFrame fa = a.render(0.3), fb = b.render(0.3), fc = c.render(0.3);
  EXPECT_EQ(cv::norm(fa.bgr, fb.bgr, cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(fa.mask, fb.mask, cv::NORM_INF), 0.0);
  EXPECT_GT(cv::norm(fa.bgr, fc.bgr, cv::NORM_L1), 0.0);
  // Frame order does not matter.
  b.render(0.1);
  EXPECT_EQ(cv::norm(fa.bgr, b.render(0.3).bgr, cv::NORM_INF), 0.0);

  // Noise spread on a patch of background matches sqrt(read^2 + shot * level).
  RenderConfig quiet = cfg;
  quiet.sensor_noise = false;
  VideoRenderer clean(scene, cam, traj, quiet, Rng(1));
  const cv::Mat ref = clean.render(0.3).bgr;
  const cv::Rect patch(0, 0, 80, 40);
  cv::Mat noisy_f, ref_f;
  fa.bgr(patch).convertTo(noisy_f, CV_32F);
  ref(patch).convertTo(ref_f, CV_32F);
  cv::Scalar mean_level = cv::mean(ref_f);
  cv::Scalar mu, sd;
  const cv::Mat residual = noisy_f - ref_f;
  cv::meanStdDev(residual.reshape(1), mu, sd);
  const double level = (mean_level[0] + mean_level[1] + mean_level[2]) / 3.0;
  const double expected =
      std::sqrt(cfg.read_noise_dn * cfg.read_noise_dn + cfg.shot_noise_dn * level);
  EXPECT_NEAR(sd[0], expected, 0.15 * expected);
}

TEST(SimRenderer, EveryEnvironmentRendersAFloorAndABackdropSmoke) {
  CameraOptions o = small_camera();
  o.pitch_deg = aim_pitch_deg(o, 1.4, 6.0, 0.7);
  const CameraModel cam(o);
  for (Environment env : kAllEnvironments) {
    Rng rng = make_rng(1, 0, RngStream::kScene);
    const SceneParams sp = random_scene_params(env, 6.0, 1.4, rng);
    EXPECT_GT(sp.backdrop_depth_m, 6.0);
    for (const Distractor& d : sp.distractors) EXPECT_GT(d.depth_m, 6.0);
    const Scene scene(sp, cam);
    cv::Scalar mu, sd;
    cv::meanStdDev(scene.background_bgr(), mu, sd);
    EXPECT_GT(sd[0] + sd[1] + sd[2], 5.0) << to_string(env);  // not a flat colour
    EXPECT_EQ(parse_environment(to_string(env)), env);
  }
  EXPECT_THROW(parse_environment("beach"), Error);
}

TEST(SimRenderer, WalkingAndHammerAreDrawnAndMasked) {
  CameraOptions o = small_camera(0.003);
  o.pitch_deg = aim_pitch_deg(o, 1.4, 4.0, 0.7);
  const CameraModel cam(o);
  const Scene scene(plain_scene(), cam);
  Rng r1(1), r2(2);
  WalkParams wp;
  wp.depth_m = 4.0;
  HammerParams hp;
  hp.depth_m = 4.0;
  const Trajectory walk = make_walking_trajectory(find_human_motion("walking"), wp, r1);
  const Trajectory hammer = make_hammer_trajectory(find_human_motion("hammer"), hp, r2);
  for (const Trajectory* traj : {&walk, &hammer}) {
    VideoRenderer renderer(scene, cam, *traj, clean_config(), Rng(3));
    const double t = traj->contacts().front().t_s;
    const RenderedFrame f = renderer.render(t);
    ASSERT_TRUE(f.target_visible);
    // The contact point sits at the bottom edge of the mask.
    Eigen::Vector2d c;
    ASSERT_TRUE(cam.project(traj->contacts().front().position_m, &c));
    EXPECT_NEAR(f.bbox.br().y - 1, c.y(), 3.0);
    // The leg or the hammer's handle and arm are drawn above the body but kept
    // out of the mask.
    const cv::Rect above(0, 0, f.bgr.cols, f.bbox.y);
    cv::Mat diff, grey;
    cv::absdiff(f.bgr(above), renderer.background_bgr()(above), diff);
    cv::cvtColor(diff, grey, cv::COLOR_BGR2GRAY);
    EXPECT_GT(cv::countNonZero(grey > 20), 20);
    EXPECT_EQ(cv::countNonZero(f.mask(above)), 0);
  }
}

}  // namespace
}  // namespace fbd::sim
