// What phones record besides a telescope on a tripod at 240 fps: mixed capture
// rates, no zoom, global shutters, handheld shake and cluttered backgrounds.
// Each option changes what it should and nothing else.
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include <cmath>
#include <map>
#include <set>
#include <sstream>

#include "../support/temp_dir.h"
#include "render_fixture.h"
#include "fbd/core/atomic_file.h"
#include "fbd/core/error.h"
#include "fbd/core/log.h"
#include "fbd/io/h5_store.h"
#include "fbd/io/manifest.h"
#include "fbd/io/media_reader.h"
#include "fbd/io/rig.h"
#include "fbd/io/truth.h"
#include "fbd/sim/camera_shake.h"
#include "fbd/sim/dataset_writer.h"
#include "fbd/sim/renderer.h"
#include "fbd/sim/scenario.h"
#include "fbd/tool/command.h"
#include "fbd/tool/field_options.h"

namespace fbd::sim {
namespace {

namespace fs = std::filesystem;
using fbd::testing::TempDir;

const std::vector<double> kRates = {240, 120, 60, 30, 15};

SimulationConfig tiny(int clips = 4) {
  SimulationConfig c = simulation_profile("tiny");
  c.clips = clips;
  return c;
}

double object_size_m(const ClipPlan& p) {
  const BodyPlan& b = p.bodies.at(0);
  return b.motion == MotionKind::kFreeFall ? find_object(b.object).size_m.maxCoeff()
                                           : find_human_motion(b.object).striker.size_m.maxCoeff();
}

const Contact& first_contact(const Trajectory& t) {
  for (const Contact& k : t.contacts())
    if (k.body == 0) return k;
  throw std::runtime_error("no contact of body 0");
}

// ---- Capture draws (plans only: no media) ----

TEST(PhoneCapture, DefaultsKeepTheConfiguredCapture) {
  const SimulationConfig c = tiny();
  for (int i = 0; i < 40; ++i) {
    const ClipPlan p = plan_clip(c, i);
    EXPECT_EQ(p.fps, c.fps);
    EXPECT_EQ(p.readout_s, c.readout_ms * 1e-3);
    EXPECT_EQ(p.exposure_s, c.exposure_ms * 1e-3);
    EXPECT_EQ(p.shake_px, 0.0);
    EXPECT_FALSE(p.clutter);
  }
}

TEST(PhoneCapture, FpsMixDrawsEveryRateWithFramesOnBothSidesOfTheContact) {
  SimulationConfig c = tiny();
  c.fps_mix = kRates;
  std::map<double, int> seen;
  const int n = 200;
  for (int i = 0; i < n; ++i) {
    const ClipPlan p = plan_clip(c, i);
    ASSERT_NE(std::find(kRates.begin(), kRates.end(), p.fps), kRates.end()) << p.fps;
    ++seen[p.fps];
    // Each rate's readout fits its frame; a fixed exposure stays what was asked.
    EXPECT_LT(p.readout_s, 1.0 / p.fps);
    EXPECT_EQ(p.exposure_s, c.exposure_ms * 1e-3);
    // Low rates get longer clips: enough frames before and after the first contact.
    const double t = first_contact(build_trajectory(p, c.seed)).t_s;
    EXPECT_GE(std::floor(t * p.fps), c.min_frames_before_contact) << p.clip_id << " " << p.fps;
    EXPECT_GE(std::floor((p.duration_s - t) * p.fps), c.min_frames_before_contact) << p.clip_id;
  }
  ASSERT_EQ(seen.size(), kRates.size());
  for (const auto& [rate, count] : seen) EXPECT_NEAR(count, n / 5.0, n * 0.08) << rate << " fps";
}

TEST(PhoneCapture, AutoExposureFollowsTheRateUpToHalfAFrame) {
  SimulationConfig c = tiny();
  c.fps_mix = kRates;
  c.auto_exposure = true;
  std::map<double, double> longest;
  for (int i = 0; i < 300; ++i) {
    const ClipPlan p = plan_clip(c, i);
    EXPECT_LE(p.exposure_s, 0.5 / p.fps * (1 + 1e-9)) << p.fps;
    EXPECT_GE(p.exposure_s, std::min(c.exposure_ms * 1e-3, 0.5 / p.fps) * (1 - 1e-9));
    longest[p.fps] = std::max(longest[p.fps], p.exposure_s);
  }
  EXPECT_NEAR(longest[240], 1.0 / 500, 1e-12);  // slow motion stays near 2 ms
  EXPECT_NEAR(longest[30], 1.0 / 60, 1e-12);    // half the frame period
  EXPECT_NEAR(longest[15], 1.0 / 30, 1e-12);
  // Indoors (dimmer) the longest two steps; outdoors any from exposure-ms up.
  EXPECT_NEAR(auto_exposure_s(0.002, 30, true, 0.0), 1.0 / 120, 1e-12);
  EXPECT_NEAR(auto_exposure_s(0.002, 30, true, 0.99), 1.0 / 60, 1e-12);
  EXPECT_NEAR(auto_exposure_s(0.002, 30, false, 0.0), 1.0 / 500, 1e-12);
  EXPECT_NEAR(auto_exposure_s(0.003, 240, false, 0.5), 0.5 / 240, 1e-12);  // no step fits
}

TEST(PhoneCapture, SharesPickTheirClipsAndLeaveTheOtherDrawsAlone) {
  const SimulationConfig base = tiny();
  SimulationConfig c = base;
  c.no_zoom_share = 0.5;
  c.global_shutter_share = 0.5;
  c.shake_share = 1.0 / 3;
  c.clutter_share = 0.5;
  const int n = 300;
  int no_zoom = 0, zoomed = 0, global = 0, shaken = 0, cluttered = 0;
  for (int i = 0; i < n; ++i) {
    const ClipPlan a = plan_clip(base, i), b = plan_clip(c, i);
    // What collides, where and how it sounds do not depend on the capture.
    EXPECT_EQ(to_string(a.environment), to_string(b.environment));
    EXPECT_EQ(object_label(a), object_label(b));
    EXPECT_EQ(a.bodies.size(), b.bodies.size());
    EXPECT_EQ(a.temperature_c, b.temperature_c);
    EXPECT_EQ(a.snr_db, b.snr_db);
    EXPECT_EQ(a.av_offset_s, b.av_offset_s);
    if (b.zoom == 1.0 && a.zoom > 1.0) ++no_zoom;
    if (a.zoom > 1.0) ++zoomed;
    // Only a clip without zoom may be drawn nearer; the others keep their zoom
    // and distance.
    if (b.zoom > 1.0) {
      EXPECT_EQ(b.zoom, a.zoom);
      EXPECT_EQ(b.target_distance_m, a.target_distance_m);
    }
    EXPECT_LE(b.target_distance_m, a.target_distance_m * (1 + 1e-12));
    EXPECT_TRUE(b.readout_s == 0.0 || b.readout_s == base.readout_ms * 1e-3);
    global += b.readout_s == 0.0;
    if (b.shake_px > 0) {
      ++shaken;
      EXPECT_GE(b.shake_px, 0.5 * c.shake_px);
      EXPECT_LE(b.shake_px, c.shake_px);
    }
    cluttered += b.clutter;
  }
  ASSERT_GT(zoomed, 100);
  EXPECT_NEAR(no_zoom / static_cast<double>(zoomed), 0.5, 0.1);
  EXPECT_NEAR(global / static_cast<double>(n), 0.5, 0.08);
  EXPECT_NEAR(shaken / static_cast<double>(n), 1.0 / 3, 0.08);
  EXPECT_NEAR(cluttered / static_cast<double>(n), 0.5, 0.08);
}

TEST(PhoneCapture, ClipsWithoutZoomShowSmallButVisibleObjects) {
  SimulationConfig c = tiny();
  c.no_zoom_share = 1.0;
  const double focal_px = 0.5 * c.width / std::tan(0.5 * c.hfov_deg * M_PI / 180.0);
  double smallest = 1e9, largest = 0;
  for (int i = 0; i < 100; ++i) {
    const ClipPlan p = plan_clip(c, i);
    EXPECT_EQ(p.zoom, 1.0);
    EXPECT_GE(p.target_distance_m, c.distance_min_m * (1 - 1e-9));
    EXPECT_LE(p.target_distance_m, c.distance_max_m * (1 + 1e-9));
    const double z = first_contact(build_trajectory(p, c.seed)).position_m.z();
    const double px = focal_px * object_size_m(p) / z;
    EXPECT_GE(px, 0.8 * c.no_zoom_min_object_px) << p.clip_id << " " << p.bodies[0].object;
    smallest = std::min(smallest, px);
    largest = std::max(largest, px);
  }
  EXPECT_LT(smallest, 6.0);  // a few pixels ...
  EXPECT_GT(largest, 20.0);  // ... to tens of pixels
}

TEST(PhoneCapture, BadCaptureSettingsAreRefused) {
  TempDir dir;
  auto refused = [&](const std::function<void(SimulationConfig&)>& edit, const std::string& part) {
    SimulationConfig c = tiny();
    c.out = dir / "out";
    edit(c);
    try {
      validate(c);
      ADD_FAILURE() << "accepted: " << part;
    } catch (const Error& e) {
      EXPECT_EQ(e.kind(), ErrorKind::kInput);
      EXPECT_NE(std::string(e.what()).find(part), std::string::npos) << e.what();
    }
  };
  refused([](SimulationConfig& c) { c.fps_mix = {240, -30}; }, "fps-mix");
  refused([](SimulationConfig& c) { c.fps_mix = {480}; }, "readout-ms");  // 4 ms > 2.08 ms
  refused([](SimulationConfig& c) { c.shake_share = 1.5; }, "shake-share");
  refused([](SimulationConfig& c) { c.no_zoom_share = -0.1; }, "no-zoom-share");
  refused([](SimulationConfig& c) { c.global_shutter_share = 2; }, "global-shutter-share");
  refused([](SimulationConfig& c) { c.clutter_share = 2; }, "clutter-share");
  refused([](SimulationConfig& c) { c.shake_px = 100; }, "shake-px");
  SimulationConfig ok = tiny();
  ok.out = dir / "out";
  ok.fps_mix = kRates;
  ok.readout_ms = 4.0;
  EXPECT_NO_THROW(validate(ok));
}

// ---- Shake ----

TEST(CameraShake, SmoothAndWithinItsAmplitude) {
  const double amplitude = 4.0, half_diag = 183.6;
  const CameraShake shake(amplitude, half_diag, 17);
  ASSERT_TRUE(shake.active());
  EXPECT_FALSE(CameraShake().active());
  double max_x = 0, max_y = 0, max_roll = 0, max_step = 0;
  const double dt = 1e-3;
  ShakeOffset prev = shake.at(0.0);
  for (double t = dt; t < 20.0; t += dt) {
    const ShakeOffset s = shake.at(t);
    max_x = std::max(max_x, std::abs(s.dx_px));
    max_y = std::max(max_y, std::abs(s.dy_px));
    max_roll = std::max(max_roll, std::abs(s.roll_rad));
    max_step = std::max(max_step, std::hypot(s.dx_px - prev.dx_px, s.dy_px - prev.dy_px) +
                                      half_diag * std::abs(s.roll_rad - prev.roll_rad));
    prev = s;
  }
  EXPECT_LE(max_x, amplitude);
  EXPECT_LE(max_y, amplitude);
  EXPECT_GT(max_x, 0.4 * amplitude);  // it does shake
  EXPECT_LE(half_diag * max_roll, 0.5 * amplitude + 1e-9);
  EXPECT_LE(max_step, shake.max_speed_px_per_s() * dt);
  // 1–8 Hz at most a few pixels: under 2π·8·4 px/s.
  EXPECT_LT(shake.max_speed_px_per_s(), 2 * M_PI * 8 * amplitude * 1.6);
  // A function of the seed.
  EXPECT_EQ(CameraShake(amplitude, half_diag, 17).at(0.37).dx_px, shake.at(0.37).dx_px);
  EXPECT_NE(CameraShake(amplitude, half_diag, 18).at(0.37).dx_px, shake.at(0.37).dx_px);
}

using testing::clean_config;
using testing::small_camera;

// A pure green bar in mid-air, 3 m away, flying sideways at `speed_mps` (0:
// still); its bottom `drop_height_m` above the floor, 1.4 m below the camera.
Trajectory green_bar(double speed_mps, double drop_height_m = 1.1) {
  ObjectSpec bar;
  bar.name = "bar";
  bar.shape = Shape::kBox;
  bar.size_m = {0.15, 0.5, 0.1};
  bar.restitution = 0.5;
  bar.base_colour = {20, 220, 20};
  bar.accent_colour = {20, 220, 20};
  DropParams p;
  p.depth_m = 3.0;
  p.x_m = 0.2;
  p.drop_height_m = drop_height_m;
  p.release_s = 0.0;
  p.horizontal_speed_mps = speed_mps;
  p.spin_radps = 0.0;
  p.gravity_mps2 = 0.0;
  Rng rng(1);
  return make_drop_trajectory(bar, p, rng);
}

// Where the shake puts an image point: turned by its roll about the image
// centre `c0`, then shifted (written out here, apart from the renderer's warp).
cv::Point2d shaken_point(const cv::Point2d& q, const ShakeOffset& s, const cv::Point2d& c0) {
  const double rx = q.x - c0.x, ry = q.y - c0.y;
  return {std::cos(s.roll_rad) * rx - std::sin(s.roll_rad) * ry + c0.x + s.dx_px,
          std::sin(s.roll_rad) * rx + std::cos(s.roll_rad) * ry + c0.y + s.dy_px};
}

SceneParams office() {
  SceneParams s;
  s.environment = Environment::kOfficeBuilding;
  s.backdrop_depth_m = 8.0;
  return s;
}

cv::Point2d centroid(const cv::Mat& binary) {
  const cv::Moments m = cv::moments(binary, true);
  return {m.m10 / m.m00, m.m01 / m.m00};
}

// Where the image shows the green bar: the centroid of its greenness (green
// above red and blue, beyond what the grey background has).
cv::Point2d green_centroid(const cv::Mat& bgr) {
  double sum = 0, su = 0, sv = 0;
  for (int v = 0; v < bgr.rows; ++v)
    for (int u = 0; u < bgr.cols; ++u) {
      const cv::Vec3b p = bgr.at<cv::Vec3b>(v, u);
      const double g = std::max(0, p[1] - std::max(p[0], p[2]) - 30);
      sum += g;
      su += g * u;
      sv += g * v;
    }
  return {su / sum, sv / sum};
}

cv::Mat grey_f(const cv::Mat& bgr) {
  cv::Mat g, f;
  cv::cvtColor(bgr, g, cv::COLOR_BGR2GRAY);
  g.convertTo(f, CV_64F);
  return f;
}

TEST(SimShake, ShakeMovesTheViewAndTheMaskStaysOnTheObject) {
  const double readout = 0.004;
  const CameraModel cam(small_camera(readout));
  const Scene scene(office(), cam);
  const Trajectory bar = green_bar(0.0);
  RenderConfig cfg = clean_config();
  cfg.shake_px = 4.0;
  cfg.shake_seed = 7;
  VideoRenderer shaken(scene, cam, bar, cfg, Rng(1));
  VideoRenderer still(scene, cam, bar, clean_config(), Rng(1));
  const RenderedFrame ref = still.render(0.0);
  ASSERT_TRUE(ref.target_visible);
  Eigen::Vector2d centre;  // where the still bar's centre projects
  ASSERT_TRUE(cam.project(bar.pose(0.0).position_m, &centre));
  const cv::Point2d ref_c(centre.x(), centre.y());
  const cv::Point2d ref_mask = centroid(ref.mask);
  EXPECT_NEAR(ref_mask.x, ref_c.x, 0.5);
  EXPECT_NEAR(ref_mask.y, ref_c.y, 0.5);
  // The bar's shading puts its greenness a little off its centre; the shake
  // must carry that along unchanged.
  const cv::Point2d shading = green_centroid(ref.bgr) - ref_c;
  const cv::Point2d c0(0.5 * (cam.width_px() - 1), 0.5 * (cam.height_px() - 1));
  double moved = 0.0, view_moved = 0.0, mask_error = 0.0;
  const int frames = 13;
  for (int k = 0; k < frames; ++k) {
    const double t = 0.04 * k;
    SCOPED_TRACE(t);
    const RenderedFrame f = shaken.render(t);
    ASSERT_TRUE(f.target_visible);
    EXPECT_EQ(f.bbox, cv::boundingRect(f.mask));
    // The still bar moves only with the shake, as it was when its rows were read.
    const ShakeOffset s =
        shaken.shake().at(t + readout * ref_c.y / cam.height_px() + 0.5 * cfg.exposure_s);
    const cv::Point2d expected = shaken_point(ref_c, s, c0);
    // The image shows it there ...
    const cv::Point2d seen = green_centroid(f.bgr) - shading;
    EXPECT_NEAR(seen.x, expected.x, 0.2);
    EXPECT_NEAR(seen.y, expected.y, 0.2);
    // ... and the truth mask covers it there, to its half-pixel cut (each edge
    // within half a pixel of the outline).
    const cv::Point2d mc = centroid(f.mask);
    EXPECT_NEAR(mc.x, seen.x, 0.75);
    EXPECT_NEAR(mc.y, seen.y, 0.75);
    mask_error += std::hypot(mc.x - seen.x, mc.y - seen.y) / frames;
    moved = std::max(moved, std::hypot(seen.x - ref_c.x, seen.y - ref_c.y));
    // So does the background.
    const cv::Point2d shift = cv::phaseCorrelate(grey_f(ref.bgr), grey_f(f.bgr));
    const ShakeOffset sc = shaken.shake().at(t + 0.5 * readout + 0.5 * cfg.exposure_s);
    EXPECT_NEAR(std::hypot(shift.x, shift.y), std::hypot(sc.dx_px, sc.dy_px), 0.6);
    view_moved = std::max(view_moved, std::hypot(shift.x, shift.y));
  }
  EXPECT_LT(mask_error, 0.35);
  EXPECT_GT(moved, 1.5);
  EXPECT_GT(view_moved, 1.5);
  // Without shake nothing moves.
  EXPECT_EQ(cv::norm(still.render(0.3).bgr, ref.bgr, cv::NORM_INF), 0.0);
}

// Mean distance of the shaken mask's centroid from where the bar was when
// the mask's middle row was read, shaken as the shake was then.
double shaken_mask_error(double speed_mps, double drop_height_m, double readout_s,
                         double exposure_s) {
  const CameraModel cam(small_camera(readout_s));
  const Scene scene(office(), cam);
  const Trajectory bar = green_bar(speed_mps, drop_height_m);
  RenderConfig cfg = clean_config();
  cfg.exposure_s = exposure_s;
  cfg.shake_px = 4.0;
  cfg.shake_seed = 3;
  VideoRenderer shaken(scene, cam, bar, cfg, Rng(1));
  const cv::Point2d c0(0.5 * (cam.width_px() - 1), 0.5 * (cam.height_px() - 1));
  double mean_error = 0.0;
  const int frames = 12;
  for (int k = 0; k < frames; ++k) {
    const double t = 0.01 * k;
    SCOPED_TRACE(t);
    const RenderedFrame f = shaken.render(t);
    EXPECT_TRUE(f.target_visible);
    if (!f.target_visible) return 1e9;
    const cv::Point2d mc = centroid(f.mask);
    const double t_row = t + readout_s * mc.y / cam.height_px() + 0.5 * exposure_s;
    Eigen::Vector2d p;
    if (!cam.project(bar.pose(t_row).position_m, &p)) return 1e9;
    const ShakeOffset s = shaken.shake().at(t_row);
    const cv::Point2d expected = shaken_point({p.x(), p.y()}, s, c0);
    // A sheared, half-pixel-cut mask's centroid strays a little from the outline's.
    EXPECT_NEAR(mc.x, expected.x, 1.0);
    EXPECT_NEAR(mc.y, expected.y, 1.0);
    mean_error += std::hypot(mc.x - expected.x, mc.y - expected.y) / frames;
  }
  return mean_error;
}

TEST(SimShake, AMovingBlurredObjectKeepsItsMaskUnderShake) {
  EXPECT_LT(shaken_mask_error(-1.0, 1.1, 0.004, 0.004), 0.5);
}

TEST(SimShake, ShakenRowsKeepTheirRollingShutterTimes) {
  // A fast bar high in the view and a slow readout: rows timed by their place
  // in the margin-wide steady view instead of their output row would put the
  // mask about a pixel off.
  EXPECT_LT(shaken_mask_error(-10.0, 1.75, 0.03, 0.001), 0.4);
}

TEST(SimShake, LongExposuresBlurTheShake) {
  const CameraModel cam(small_camera(0.0));
  const Scene scene(office(), cam);
  auto sharpness = [&](double exposure_s) {
    RenderConfig cfg = clean_config();
    cfg.shake_px = 12.0;
    cfg.shake_seed = 5;
    cfg.exposure_s = exposure_s;
    VideoRenderer r(scene, cam, green_bar(0.0), cfg, Rng(1));
    double sum = 0;
    for (int k = 0; k < 16; ++k) {
      cv::Mat lap;
      cv::Laplacian(grey_f(r.render(0.06 * k).bgr), lap, CV_64F);
      sum += cv::mean(cv::abs(lap))[0];
    }
    return sum;
  };
  EXPECT_LT(sharpness(1.0 / 30), 0.9 * sharpness(0.002));
}

// ---- Clutter ----

TEST(SimClutter, ClutterAddsStrongTextureBehindTheTarget) {
  CameraOptions o = small_camera(0.0);
  o.pitch_deg = aim_pitch_deg(o, 1.4, 6.0, 0.7);
  const CameraModel cam(o);
  const double tan_half = 0.5 * cam.width_px() / cam.focal_px();
  for (Environment env : kAllEnvironments) {
    SCOPED_TRACE(to_string(env));
    Rng rng = make_rng(1, 0, RngStream::kScene);
    const SceneParams plain = random_scene_params(env, 6.0, 1.4, rng);
    SceneParams cluttered = plain;
    add_clutter(&cluttered, 6.0, tan_half, 11);
    // The rest of the scene is as it was drawn.
    EXPECT_EQ(cluttered.texture_seed, plain.texture_seed);
    EXPECT_EQ(cluttered.distractors.size(), plain.distractors.size());
    EXPECT_EQ(cluttered.lighting.gain, plain.lighting.gain);
    EXPECT_EQ(cluttered.backdrop_depth_m, plain.backdrop_depth_m);
    EXPECT_GT(cluttered.texture_contrast, 0.0);
    EXPECT_GE(cluttered.clutter.size(), 4u);
    EXPECT_LE(cluttered.clutter.size(), 9u);
    for (const ClutterItem& c : cluttered.clutter) {
      EXPECT_GT(c.depth_m, 6.5);  // behind the target: it never hides it
      EXPECT_LT(c.depth_m + (c.kind == ClutterKind::kBox ? c.length_m : 0.0),
                plain.backdrop_depth_m + 1.0);
    }
    auto detail = [&](const SceneParams& p) {
      cv::Mat lap;
      cv::Laplacian(grey_f(Scene(p, cam).background_bgr()), lap, CV_64F);
      return cv::mean(cv::abs(lap))[0];
    };
    EXPECT_GT(detail(cluttered), 1.3 * detail(plain));
  }
}

// ---- End to end ----

TEST(PhoneCapture, DatasetDescribesEveryClipsOwnCapture) {
  log::set_level(log::Level::kWarn);
  TempDir dir;
  SimulationConfig c = tiny(3);
  c.out = dir.path();
  c.lidar = false;
  c.fps_mix = {60, 30};
  c.auto_exposure = true;
  c.no_zoom_share = c.global_shutter_share = c.shake_share = c.clutter_share = 1.0;
  const SimulationSummary s = simulate_dataset(c);
  ASSERT_TRUE(s.failed.empty()) << s.failed.front();
  const io::Manifest m = io::read_manifest(dir / "manifest.csv");
  const io::Rig rig = io::read_rig(dir / "rig.toml");
  ASSERT_EQ(m.entries.size(), 3u);
  for (const auto& e : m.entries) {
    SCOPED_TRACE(e.clip_id);
    const io::ClipTruth t = io::read_truth(dir.path() / "truth" / (e.clip_id + ".json"));
    EXPECT_TRUE(t.fps == 60 || t.fps == 30) << t.fps;
    EXPECT_EQ(t.readout_s, 0.0);
    EXPECT_EQ(t.zoom, 1.0);
    EXPECT_GE(t.shake_px, 0.5 * c.shake_px);
    EXPECT_TRUE(t.clutter);
    EXPECT_LE(t.exposure_s, 0.5 / t.fps + 1e-12);
    // The rig's camera for the clip says the same.
    const io::CameraIntrinsics& k = rig.camera_for(e.clip_id);
    EXPECT_EQ(k.rolling_shutter_readout_s, 0.0);
    EXPECT_NEAR(k.exposure_s, t.exposure_s, 1e-9);
    EXPECT_EQ(k.zoom, 1.0);
    // The video runs at the clip's rate.
    const auto times = io::MediaReader(m.resolve(e.video)).frame_times_s();
    ASSERT_EQ(times.size(), t.frames.size());
    ASSERT_GT(times.size(), 2u * c.min_frames_before_contact);
    EXPECT_NEAR(times[1] - times[0], 1.0 / t.fps, 1e-4);
    // The truth boxes are the masks' boxes, shake and all.
    const io::H5Store store = io::H5Store::open_read(dir.path() / "truth" / t.mask_file);
    const std::vector<uint8_t> labels = store.read<uint8_t>("/mask");
    ASSERT_EQ(labels.size(), t.frames.size() * c.width * c.height);
    int visible = 0;
    for (size_t f = 0; f < t.frames.size(); ++f) {
      const cv::Mat mask(c.height, c.width, CV_8UC1,
                         const_cast<uint8_t*>(labels.data() + f * c.width * c.height));
      const cv::Rect box = cv::boundingRect(mask);
      EXPECT_EQ(t.frames[f].visible, box.area() > 0);
      if (!t.frames[f].visible) continue;
      ++visible;
      EXPECT_EQ(t.frames[f].bbox, (std::array<int, 4>{box.x, box.y, box.width, box.height}));
    }
    EXPECT_GT(visible, 0);
  }
}

TEST(PhoneCapture, RerunOfAnOlderDatasetWithoutTheNewKeysIsAccepted) {
  log::set_level(log::Level::kWarn);
  TempDir dir;
  SimulationConfig c = tiny(1);
  c.out = dir.path();
  c.lidar = false;
  ASSERT_EQ(simulate_dataset(c).generated, 1);
  // A simulate.toml written before these options existed.
  const fs::path settings = dir / "simulate.toml";
  std::string text = read_text_file(settings), older;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) {
    bool added = false;
    for (const char* key : {"fps-mix", "min-frames-before-contact", "auto-exposure", "no-zoom-",
                            "global-shutter", "shake-", "clutter-"})
      added |= line.rfind(key, 0) == 0;
    if (!added) older += line + "\n";
  }
  ASSERT_LT(older.size(), text.size());
  write_text_file_atomic(settings, older);
  const SimulationSummary again = simulate_dataset(c);
  EXPECT_EQ(again.skipped, 1);
  EXPECT_EQ(again.generated, 0);
  // Turning one of them on is other settings.
  write_text_file_atomic(settings, older);
  c.global_shutter_share = 0.5;
  EXPECT_THROW(simulate_dataset(c), Error);
}

TEST(PhoneCapture, ThePhonePresetTurnsTheOptionsOnOverAnyProfile) {
  tool::Command cmd("fbd-simulate", "test");
  tool::FieldOptions<SimulationConfig> fields(cmd.app(), simulation_profile("quick"),
                                              [](auto v) { visit_simulation_fields(v); });
  const std::string preset = std::string(FBD_SOURCE_DIR) + "/configs/fbd-simulate-phone.toml";
  const char* argv[] = {"fbd-simulate", "--profile", "tiny", "--config", preset.c_str()};
  ASSERT_EQ(cmd.parse(5, argv), -1);
  const SimulationConfig c = fields.apply(simulation_profile(fields.parsed().profile));
  EXPECT_EQ(c.width, 320);  // still the tiny profile
  EXPECT_EQ(c.fps_mix, kRates);
  EXPECT_TRUE(c.auto_exposure);
  EXPECT_EQ(c.no_zoom_share, 0.5);
  EXPECT_EQ(c.global_shutter_share, 0.5);
  EXPECT_NEAR(c.shake_share, 1.0 / 3, 0.01);
  EXPECT_GT(c.clutter_share, 0.0);
}

}  // namespace
}  // namespace fbd::sim
