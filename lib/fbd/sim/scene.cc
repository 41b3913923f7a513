#include "fbd/sim/scene.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <random>

#include "fbd/core/error.h"
#include "fbd/core/math_constants.h"

namespace fbd::sim {
namespace {

uint64_t hash3(int64_t a, int64_t b, uint64_t seed) {
  return splitmix64(splitmix64(static_cast<uint64_t>(a) * 0x9E3779B1ull + seed) ^
                    static_cast<uint64_t>(b));
}
// Uniform in [0, 1) from integer lattice coordinates.
double hash01(int64_t a, int64_t b, uint64_t seed) {
  return static_cast<double>(hash3(a, b, seed) >> 11) * (1.0 / 9007199254740992.0);
}
// Smooth value noise in [0, 1).
double value_noise(double x, double y, uint64_t seed) {
  const double fx = std::floor(x), fy = std::floor(y);
  const int64_t ix = static_cast<int64_t>(fx), iy = static_cast<int64_t>(fy);
  const double tx = x - fx, ty = y - fy;
  const double sx = tx * tx * (3 - 2 * tx), sy = ty * ty * (3 - 2 * ty);
  const double a = hash01(ix, iy, seed), b = hash01(ix + 1, iy, seed);
  const double c = hash01(ix, iy + 1, seed), d = hash01(ix + 1, iy + 1, seed);
  return (a + (b - a) * sx) + ((c + (d - c) * sx) - (a + (b - a) * sx)) * sy;
}

cv::Vec3f rgb(double r, double g, double b) {  // BGR from readable RGB
  return cv::Vec3f(static_cast<float>(b), static_cast<float>(g), static_cast<float>(r));
}
cv::Vec3f mix(const cv::Vec3f& a, const cv::Vec3f& b, double t) {
  return a * static_cast<float>(1 - t) + b * static_cast<float>(t);
}
// Fades a pattern feature of size `feature_m` out when a pixel covers more than it.
double detail(double footprint_m, double feature_m) {
  return std::clamp(1.5 - footprint_m / feature_m, 0.0, 1.0);
}
// 1 on a line of half-width w around multiples of `period`, soft edge.
double grid_line(double x, double period, double half_width, double footprint) {
  const double d = std::abs(x - period * std::round(x / period));
  const double edge = std::max(footprint, 1e-4);
  return std::clamp((half_width - d) / edge + 0.5, 0.0, 1.0) * detail(footprint, half_width * 2);
}

cv::Vec3f floor_colour(Environment env, double x, double z, double fp, uint64_t seed) {
  switch (env) {
    case Environment::kApartment:
    case Environment::kBasketballCourt: {
      const bool court = env == Environment::kBasketballCourt;
      const double plank_w = court ? 0.057 : 0.12, plank_l = court ? 2.0 : 1.2;
      const int64_t i = static_cast<int64_t>(std::floor(x / plank_w));
      const double zoff = hash01(i, 7, seed) * plank_l;
      const int64_t j = static_cast<int64_t>(std::floor((z + zoff) / plank_l));
      const double tone = hash01(i, j, seed);
      cv::Vec3f c = court ? mix(rgb(205, 160, 105), rgb(225, 185, 130), tone)
                          : mix(rgb(140, 90, 55), rgb(175, 120, 75), tone);
      const double grain = value_noise(x / 0.004, z / 0.15, seed + 3);
      c *= static_cast<float>(1.0 + 0.12 * (grain - 0.5) * detail(fp, 0.01));
      const double seam =
          std::max(grid_line(x, plank_w, 0.0015, fp), grid_line(z + zoff, plank_l, 0.0015, fp));
      c = mix(c, c * 0.55f, seam);
      if (court) {
        const double lw = 0.025;
        double line = std::max(grid_line(x + 3.0, 6.0, lw, fp), grid_line(z - 1.0, 7.0, lw, fp));
        const double rr = std::hypot(x, z - 8.0);
        line = std::max(line,
                        std::clamp((lw - std::abs(rr - 1.8)) / std::max(fp, 1e-4) + 0.5, 0.0, 1.0));
        c = mix(c, rgb(240, 240, 235), line);
      }
      return c;
    }
    case Environment::kOfficeBuilding: {
      const int64_t i = static_cast<int64_t>(std::floor(x / 0.6));
      const int64_t j = static_cast<int64_t>(std::floor(z / 0.6));
      cv::Vec3f c = mix(rgb(150, 150, 145), rgb(170, 168, 160), hash01(i, j, seed));
      c *= static_cast<float>(1.0 + 0.15 * (value_noise(x / 0.01, z / 0.01, seed) - 0.5) *
                                        detail(fp, 0.02));
      const double grout = std::max(grid_line(x, 0.6, 0.003, fp), grid_line(z, 0.6, 0.003, fp));
      return mix(c, rgb(95, 95, 92), grout);
    }
    case Environment::kCampusPavement: {
      const double bw = 0.2, bh = 0.1;
      const int64_t row = static_cast<int64_t>(std::floor(z / bh));
      const double xs = x + (row % 2 ? 0.5 * bw : 0.0);
      const int64_t col = static_cast<int64_t>(std::floor(xs / bw));
      const double tone = hash01(col, row, seed);
      cv::Vec3f c = mix(rgb(150, 85, 70), rgb(185, 120, 95), tone);
      c *= static_cast<float>(1.0 + 0.2 * (value_noise(x / 0.02, z / 0.02, seed) - 0.5) *
                                        detail(fp, 0.03));
      const double joint = std::max(grid_line(xs, bw, 0.004, fp), grid_line(z, bh, 0.004, fp));
      return mix(c, rgb(90, 85, 80), joint);
    }
    case Environment::kResidentialArea: {
      cv::Vec3f c = rgb(80, 80, 82);
      const double n = value_noise(x / 0.015, z / 0.015, seed) * 0.6 +
                       value_noise(x / 0.5, z / 0.5, seed + 1) * 0.4;
      c *= static_cast<float>(0.8 + 0.4 * n * detail(fp, 0.02) + 0.2 * (1 - detail(fp, 0.02)));
      // Dashed centre line along z.
      const double dash = std::fmod(std::abs(z), 6.0) < 3.0 ? 1.0 : 0.0;
      const double line =
          std::clamp((0.06 - std::abs(x - 2.5)) / std::max(fp, 1e-4) + 0.5, 0.0, 1.0);
      return mix(c, rgb(230, 210, 120), line * dash);
    }
  }
  return rgb(128, 128, 128);
}

cv::Vec3f sky_colour(double elevation, double x, double y, uint64_t seed) {
  cv::Vec3f c = mix(rgb(200, 220, 240), rgb(90, 140, 210), std::clamp(elevation * 3.0, 0.0, 1.0));
  const double cloud = value_noise(x * 0.05, y * 0.12, seed + 11);
  return mix(c, rgb(245, 245, 248), std::clamp((cloud - 0.55) * 3.0, 0.0, 0.8));
}

// Backdrop plane at z = D: x across, h = height above the floor.
cv::Vec3f backdrop_colour(Environment env, double x, double h, double fp, double elevation,
                          uint64_t seed, bool* is_sky) {
  *is_sky = false;
  switch (env) {
    case Environment::kApartment: {
      if (h < 0.1) return rgb(235, 232, 225);  // skirting board
      if (x > 1.0 && x < 1.9 && h < 2.05) {
        const double panel = grid_line(h, 0.7, 0.01, fp);
        return mix(rgb(120, 80, 50), rgb(80, 50, 30), panel);
      }
      if (x > -2.6 && x < -1.0 && h > 0.9 && h < 2.1) {
        const bool frame =
            x < -2.55 || x > -1.05 || h < 0.95 || h > 2.05 || std::abs(x + 1.8) < 0.03;
        return frame ? rgb(240, 240, 240) : rgb(170, 200, 225);
      }
      const double n = value_noise(x / 0.3, h / 0.3, seed);
      return rgb(225, 210, 185) * static_cast<float>(0.95 + 0.08 * n);
    }
    case Environment::kBasketballCourt: {
      if (h < 2.0) return rgb(40, 70, 150);  // wall pads
      if (h < 5.0) {
        const double step = std::fmod(h - 2.0, 0.45) / 0.45;
        const double seat = hash01(static_cast<int64_t>(std::floor(x / 0.5)),
                                   static_cast<int64_t>(std::floor((h - 2.0) / 0.45)), seed);
        cv::Vec3f c = step < 0.3 ? rgb(90, 90, 95) : rgb(180, 40, 40);
        return seat > 0.92 ? rgb(230, 230, 90) : c;
      }
      return rgb(190, 185, 175);
    }
    case Environment::kOfficeBuilding: {
      if (h < 0.08) return rgb(60, 60, 60);
      const double bay = std::fmod(x + 1000.0, 3.0);
      if (bay > 0.4 && bay < 2.6 && h > 0.8 && h < 2.3) {
        const bool mullion = std::abs(bay - 1.5) < 0.03;
        return mullion ? rgb(120, 120, 125) : rgb(150, 175, 195);
      }
      return rgb(205, 205, 200);
    }
    case Environment::kCampusPavement:
    case Environment::kResidentialArea: {
      const bool homes = env == Environment::kResidentialArea;
      const double width = homes ? 10.0 : 16.0;
      const int64_t b = static_cast<int64_t>(std::floor(x / width));
      const double bx = x - b * width;
      const double gap = homes ? 2.0 : 1.0;
      const double height =
          homes ? 4.5 + 2.5 * hash01(b, 1, seed) : 8.0 + 16.0 * hash01(b, 1, seed);
      const double roof = homes ? 2.0 : 0.0;
      const bool in_wall = bx > gap && bx < width - gap && h < height;
      const double roof_top = height + roof * (1.0 - std::abs(bx - width / 2) / (width / 2 - gap));
      if (in_wall) {
        const cv::Vec3f facade =
            homes ? mix(rgb(220, 205, 180), rgb(180, 140, 120), hash01(b, 2, seed))
                  : mix(rgb(170, 150, 130), rgb(200, 200, 195), hash01(b, 2, seed));
        const double wx = std::fmod(bx - gap, homes ? 2.5 : 2.0), wy = std::fmod(h, 3.2);
        const bool window = wx > 0.6 && wx < 1.7 && wy > 1.0 && wy < 2.4 && h > 0.9;
        if (window && detail(fp, 0.3) > 0.5) return rgb(110, 130, 150);
        return facade;
      }
      if (homes && bx > gap && bx < width - gap && h < roof_top) return rgb(120, 60, 50);
      if (h < 1.0 && homes) return rgb(90, 120, 70);  // hedge
      *is_sky = true;
      return sky_colour(elevation, x, h, seed);
    }
  }
  return rgb(128, 128, 128);
}

// The strong texture of a cluttered scene at surface point (a, b) in metres:
// stains at three scales scale the colour, and dark and bright speckles
// (gravel, leaves, stickers) cover some 2.5 cm cells; both fade where a pixel
// covers more than their features.
cv::Vec3f clutter_texture(const cv::Vec3f& c, double a, double b, double fp, double contrast,
                          uint64_t seed) {
  const double stains = 0.5 * value_noise(a / 0.04, b / 0.04, seed + 31) +
                        0.3 * value_noise(a / 0.15, b / 0.15, seed + 32) +
                        0.2 * value_noise(a / 0.6, b / 0.6, seed + 33);
  cv::Vec3f out = c * static_cast<float>(1.0 + contrast * 1.2 * (stains - 0.5) * detail(fp, 0.05));
  const double h = hash01(static_cast<int64_t>(std::floor(a / 0.025)),
                          static_cast<int64_t>(std::floor(b / 0.025)), seed + 34);
  if (h > 0.9)
    out = mix(out, h > 0.95 ? rgb(245, 240, 225) : rgb(25, 22, 20),
              0.75 * std::min(1.0, contrast) * detail(fp, 0.025));
  return out;
}

// Posters, signs and shelves on a wall of a cluttered scene: bold rectangles,
// some striped, in half of the cells of a 1.2 m × 1 m grid.
bool wall_poster(double x, double h, double fp, uint64_t seed, cv::Vec3f* colour) {
  if (h < 0.3 || detail(fp, 0.1) <= 0.0) return false;
  const int64_t i = static_cast<int64_t>(std::floor(x / 1.2));
  const int64_t j = static_cast<int64_t>(std::floor(h / 1.0));
  if (hash01(i, j, seed + 41) < 0.5) return false;
  const double fx = x / 1.2 - i, fy = h - j;
  const double mx = 0.08 + 0.2 * hash01(i, j, seed + 42), my = 0.08 + 0.2 * hash01(i, j, seed + 43);
  if (fx < mx || fx > 1 - mx || fy < my || fy > 1 - my) return false;
  cv::Vec3f c = rgb(255 * hash01(i, j, seed + 44), 255 * hash01(i, j, seed + 45),
                    255 * hash01(i, j, seed + 46));
  if (hash01(i, j, seed + 47) > 0.5 && std::fmod(fy, 0.1) < 0.05) c = rgb(240, 240, 235);
  *colour = c;
  return true;
}

void draw_tree(cv::Mat& img, const CameraModel& cam, double ground_y, const TreeShape& tree) {
  Eigen::Vector2d base, top;
  if (!cam.project({tree.x_m, ground_y, tree.depth_m}, &base) ||
      !cam.project({tree.x_m, ground_y - tree.trunk_height_m, tree.depth_m}, &top))
    return;
  const double px_per_m = cam.focal_px() / tree.depth_m;
  const int trunk_w = std::max(1, static_cast<int>(tree.trunk_width_m * px_per_m));
  cv::line(img, cv::Point(cvRound(base.x()), cvRound(base.y())),
           cv::Point(cvRound(top.x()), cvRound(top.y())), cv::Scalar(40, 60, 85), trunk_w,
           cv::LINE_AA);
  for (const TreeShape::Disc& d : tree.crown) {
    const cv::Vec3f c = tree.leaf * d.shade;
    cv::circle(
        img, cv::Point(cvRound(top.x() + d.dx_m * px_per_m), cvRound(top.y() + d.dy_m * px_per_m)),
        std::max(1, static_cast<int>(d.radius_m * px_per_m)), cv::Scalar(c[0], c[1], c[2]), -1,
        cv::LINE_AA);
  }
}

}  // namespace

std::string to_string(Environment env) {
  switch (env) {
    case Environment::kApartment:
      return "apartment";
    case Environment::kBasketballCourt:
      return "basketball_court";
    case Environment::kOfficeBuilding:
      return "office_building";
    case Environment::kCampusPavement:
      return "campus_pavement";
    case Environment::kResidentialArea:
      return "residential_area";
  }
  return "unknown";
}

Environment parse_environment(const std::string& name) {
  for (Environment e : kAllEnvironments)
    if (to_string(e) == name) return e;
  throw_input_error(name,
                    "unknown environment (valid: apartment, basketball_court, office_building, "
                    "campus_pavement, residential_area)",
                    "environment");
}

bool is_indoor(Environment env) {
  return env == Environment::kApartment || env == Environment::kBasketballCourt ||
         env == Environment::kOfficeBuilding;
}

std::string to_string(DistractorKind kind) {
  switch (kind) {
    case DistractorKind::kWalker:
      return "walker";
    case DistractorKind::kCar:
      return "car";
    case DistractorKind::kBranch:
      return "branch";
  }
  return "unknown";
}

cv::Vec3f colour_temperature_gain(double kelvin) {
  const double t = std::clamp((kelvin - 5500.0) / 3000.0, -1.5, 1.5);
  const double r = 1.0 - 0.25 * t, b = 1.0 + 0.3 * t, g = 1.0 - 0.03 * std::abs(t);
  return cv::Vec3f(static_cast<float>(b), static_cast<float>(g), static_cast<float>(r));
}

SceneParams random_scene_params(Environment env, double target_depth_m, double ground_y_m, Rng& rng,
                                bool allow_distractors) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  SceneParams p;
  p.environment = env;
  p.ground_y_m = ground_y_m;
  p.texture_seed = rng();
  const bool indoor = is_indoor(env);
  const double extra = indoor ? 2.0 + 6.0 * u(rng) : 8.0 + 40.0 * u(rng);
  p.backdrop_depth_m = target_depth_m + extra;
  p.ceiling_height_m = env == Environment::kBasketballCourt ? 9.0 : 2.5 + 0.4 * u(rng);
  Lighting& l = p.lighting;
  l.gain = indoor ? 0.65 + 0.5 * u(rng) : 0.85 + 0.45 * u(rng);
  l.colour_temperature_k = indoor ? 2800 + 2800 * u(rng) : 4800 + 2200 * u(rng);
  l.gradient_strength = 0.25 * u(rng);
  l.gradient_angle_rad = 2 * kPi * u(rng);
  if (u(rng) < 0.4) {
    l.shadow_strength = 0.2 + 0.35 * u(rng);
    l.shadow_u = u(rng);
    l.shadow_v = 0.6 + 0.4 * u(rng);
    l.shadow_radius = 0.15 + 0.3 * u(rng);
  }
  if (allow_distractors && u(rng) < 0.5) {
    const int n = 1 + static_cast<int>(u(rng) * 2.0);
    for (int i = 0; i < n; ++i) {
      Distractor d;
      const double pick = u(rng);
      const double behind =
          target_depth_m + 1.0 + (p.backdrop_depth_m - target_depth_m - 1.0) * (0.2 + 0.7 * u(rng));
      d.depth_m = std::max(behind, target_depth_m + 0.5);
      d.phase_rad = 2 * kPi * u(rng);
      const double half_view = 0.6 * d.depth_m;  // roughly the visible half-width
      if (!indoor && pick < 0.35) {
        d.kind = DistractorKind::kCar;
        d.speed_mps = (u(rng) < 0.5 ? -1 : 1) * (4.0 + 8.0 * u(rng));
        d.x0_m = -d.speed_mps * 0.4 + (u(rng) - 0.5) * half_view;
        d.colour =
            Bgr{static_cast<uint8_t>(40 + 180 * u(rng)), static_cast<uint8_t>(40 + 180 * u(rng)),
                static_cast<uint8_t>(40 + 180 * u(rng))};
      } else if (!indoor && pick < 0.6) {
        d.kind = DistractorKind::kBranch;
        d.depth_m = p.backdrop_depth_m - 0.5;
        d.x0_m = (u(rng) - 0.5) * 1.4 * half_view;
        d.speed_mps = 0.3 + 0.6 * u(rng);
        d.colour = Bgr{50, 120, 60};
      } else {
        d.kind = DistractorKind::kWalker;
        d.speed_mps = (u(rng) < 0.5 ? -1 : 1) * (0.9 + 0.8 * u(rng));
        d.x0_m = (u(rng) - 0.5) * 2.0 * half_view;
        d.colour =
            Bgr{static_cast<uint8_t>(30 + 150 * u(rng)), static_cast<uint8_t>(30 + 150 * u(rng)),
                static_cast<uint8_t>(30 + 150 * u(rng))};
      }
      p.distractors.push_back(d);
    }
  }
  return p;
}

Scene::Scene(SceneParams params, const CameraModel& camera)
    : params_(std::move(params)), camera_(camera) {
  if (!(params_.ground_y_m > 0.0))
    throw_input_error("scene", "camera height above the floor must be > 0", "ground_y_m");
  if (!(params_.backdrop_depth_m > 0.5))
    throw_input_error("scene", "backdrop must be more than 0.5 m away", "backdrop_depth_m");
  render_static();
}

void Scene::render_static() {
  const int w = camera_.width_px(), h = camera_.height_px();
  const Environment env = params_.environment;
  const uint64_t seed = params_.texture_seed;
  const double gy = params_.ground_y_m, D = params_.backdrop_depth_m;
  const bool indoor = is_indoor(env);
  const double ceil_y = gy - params_.ceiling_height_m;
  const double f = camera_.focal_px();
  cv::Mat albedo(h, w, CV_32FC3);
  for (int v = 0; v < h; ++v) {
    cv::Vec3f* row = albedo.ptr<cv::Vec3f>(v);
    for (int u = 0; u < w; ++u) {
      const Eigen::Vector3d d = camera_.pixel_ray_world(u, v);
      const double len = d.norm();
      const double elevation = -d.y() / len;
      cv::Vec3f c;
      double s_floor = d.y() > 1e-9 ? gy / d.y() : INFINITY;
      double s_ceil = indoor && d.y() < -1e-9 ? ceil_y / d.y() : INFINITY;
      const double s_back = d.z() > 1e-9 ? D / d.z() : INFINITY;
      if (s_floor * d.z() < D && std::isfinite(s_floor)) {
        const double dist = s_floor * len;
        const double fp = dist / f / std::max(d.y() / len, 0.03);
        c = floor_colour(env, s_floor * d.x(), s_floor * d.z(), fp, seed);
        if (params_.texture_contrast > 0)
          c = clutter_texture(c, s_floor * d.x(), s_floor * d.z(), fp, params_.texture_contrast,
                              seed);
        // Far floor gets slightly hazier outdoors, darker toward the wall indoors.
        const double haze = indoor ? 0.0 : std::clamp(dist / 150.0, 0.0, 0.4);
        c = mix(c, rgb(190, 200, 210), haze);
      } else if (std::isfinite(s_ceil) && s_ceil * d.z() < D) {
        const double fp = s_ceil * len / f / std::max(-d.y() / len, 0.03);
        const double x = s_ceil * d.x(), z = s_ceil * d.z();
        const double tile = std::max(grid_line(x, 0.6, 0.01, fp), grid_line(z, 0.6, 0.01, fp));
        c = mix(rgb(235, 235, 230), rgb(190, 190, 185), tile);
        if (env == Environment::kBasketballCourt) c = rgb(70, 70, 75);
      } else if (std::isfinite(s_back)) {
        const double x = s_back * d.x(), height = gy - s_back * d.y();
        const double fp = s_back * len / f;
        bool sky = false;
        c = backdrop_colour(env, x, height, fp, elevation, seed, &sky);
        if (params_.texture_contrast > 0 && !sky) {
          cv::Vec3f poster;
          if (wall_poster(x, height, fp, seed, &poster)) c = mix(c, poster, detail(fp, 0.1));
          c = clutter_texture(c, x, height, fp, params_.texture_contrast, seed + 7);
        }
        if (!indoor && !sky) c = mix(c, rgb(190, 200, 210), std::clamp(D / 300.0, 0.0, 0.4));
      } else {
        c = indoor ? rgb(200, 200, 200) : sky_colour(elevation, d.x() / len, d.y() / len, seed);
      }
      row[u] = c;
    }
  }
  for (const TreeShape& tree : scene_trees(params_, camera_))
    draw_tree(albedo, camera_, params_.ground_y_m, tree);
  if (!params_.clutter.empty()) draw_clutter(albedo);

  // Illumination map.
  const Lighting& l = params_.lighting;
  const cv::Vec3f tint =
      colour_temperature_gain(l.colour_temperature_k) * static_cast<float>(l.gain);
  light_gain_.create(h, w, CV_32FC3);
  const double gx = std::cos(l.gradient_angle_rad), gyy = std::sin(l.gradient_angle_rad);
  for (int v = 0; v < h; ++v) {
    cv::Vec3f* row = light_gain_.ptr<cv::Vec3f>(v);
    for (int u = 0; u < w; ++u) {
      const double nu = (u + 0.5) / w - 0.5, nv = (v + 0.5) / h - 0.5;
      double m = 1.0 + l.gradient_strength * 2.0 * (nu * gx + nv * gyy);
      const double du = (u + 0.5) / w - l.shadow_u, dv = ((v + 0.5) / h - l.shadow_v) * h / w;
      const double rr = (du * du + dv * dv) / std::max(l.shadow_radius * l.shadow_radius, 1e-6);
      m *= 1.0 - l.shadow_strength / (1.0 + std::exp(8.0 * (rr - 1.0)));
      row[u] = tint * static_cast<float>(std::max(m, 0.05));
    }
  }
  mean_gain_ = tint;
  cv::Mat lit;
  cv::multiply(albedo, light_gain_, lit);
  lit.convertTo(background_bgr_, CV_8UC3);
}

std::vector<TreeShape> scene_trees(const SceneParams& params, const CameraModel& camera) {
  std::vector<TreeShape> out;
  if (is_indoor(params.environment)) return out;
  const uint64_t seed = params.texture_seed;
  const double D = params.backdrop_depth_m;
  const int n = 3 + static_cast<int>(hash01(1, 2, seed) * 4);
  for (int i = 0; i < n; ++i) {
    TreeShape t;
    t.depth_m = D * (0.75 + 0.2 * hash01(i, 10, seed));
    t.x_m = (hash01(i, 11, seed) - 0.5) * 1.6 * t.depth_m * camera.width_px() / camera.focal_px();
    t.trunk_height_m = 2.0 + 2.0 * hash01(i, 12, seed);
    const double crown_r = 1.3 + 1.5 * hash01(i, 13, seed);
    t.leaf = rgb(50 + 40 * hash01(i, 14, seed), 110 + 50 * hash01(i, 15, seed), 45);
    const uint64_t shape_seed = hash3(i, 16, seed);
    for (int k = 0; k < 7; ++k) {
      TreeShape::Disc d;
      d.dx_m = (hash01(k, 1, shape_seed) - 0.5) * crown_r * 1.2;
      d.dy_m = (hash01(k, 2, shape_seed) - 0.5) * crown_r;
      d.radius_m = crown_r * (0.45 + 0.3 * hash01(k, 3, shape_seed));
      d.shade = static_cast<float>(0.8 + 0.35 * hash01(k, 4, shape_seed));
      t.crown.push_back(d);
    }
    out.push_back(std::move(t));
  }
  return out;
}

bool backdrop_is_sky(const SceneParams& params, double x_m, double height_m) {
  bool sky = false;
  backdrop_colour(params.environment, x_m, height_m, 1.0, 0.0, params.texture_seed, &sky);
  return sky;
}

void Scene::draw_clutter(cv::Mat& albedo) const {
  const double gy = params_.ground_y_m;
  std::vector<const ClutterItem*> order;
  for (const ClutterItem& c : params_.clutter) order.push_back(&c);
  std::stable_sort(order.begin(), order.end(), [](const ClutterItem* a, const ClutterItem* b) {
    return a->depth_m > b->depth_m;  // far first, so near ones cover them
  });
  auto fill = [&](std::initializer_list<Eigen::Vector3d> corners, const cv::Vec3f& c) {
    std::vector<cv::Point> pts;
    for (const Eigen::Vector3d& p : corners) {
      Eigen::Vector2d q;
      if (!camera_.project(p, &q)) return;
      pts.emplace_back(cvRound(q.x() * 16), cvRound(q.y() * 16));  // 4 fractional bits
    }
    cv::fillConvexPoly(albedo, pts, cv::Scalar(c[0], c[1], c[2]), cv::LINE_AA, 4);
  };
  using V = Eigen::Vector3d;
  for (const ClutterItem* it : order) {
    const cv::Vec3f col(it->colour.b, it->colour.g, it->colour.r);
    const cv::Vec3f acc(it->accent.b, it->accent.g, it->accent.r);
    const double x0 = it->x_m - 0.5 * it->width_m, x1 = it->x_m + 0.5 * it->width_m;
    const double top = gy - it->height_m, z0 = it->depth_m;
    if (it->kind == ClutterKind::kBox) {
      const double z1 = z0 + it->length_m;
      if (top > 0)
        fill({V(x0, top, z0), V(x1, top, z0), V(x1, top, z1), V(x0, top, z1)}, col * 1.15f);
      // The side that faces the optical axis is seen too.
      if (x0 > 0) fill({V(x0, top, z0), V(x0, top, z1), V(x0, gy, z1), V(x0, gy, z0)}, col * 0.7f);
      if (x1 < 0) fill({V(x1, top, z0), V(x1, top, z1), V(x1, gy, z1), V(x1, gy, z0)}, col * 0.7f);
      fill({V(x0, top, z0), V(x1, top, z0), V(x1, gy, z0), V(x0, gy, z0)}, col);
      const double t0 = it->x_m - 0.06 * it->width_m, t1 = it->x_m + 0.06 * it->width_m;
      fill({V(t0, top, z0), V(t1, top, z0), V(t1, gy, z0), V(t0, gy, z0)}, acc * 0.9f);
    } else {
      // A pole: lit left half, shaded right half, optional painted bands.
      fill({V(x0, top, z0), V(it->x_m, top, z0), V(it->x_m, gy, z0), V(x0, gy, z0)}, col);
      fill({V(it->x_m, top, z0), V(x1, top, z0), V(x1, gy, z0), V(it->x_m, gy, z0)}, col * 0.7f);
      const double band = it->height_m / (2 * it->stripes + 1);
      for (int k = 0; k < it->stripes; ++k) {
        const double y0 = top + (2 * k + 1) * band, y1 = y0 + band;
        fill({V(x0, y0, z0), V(it->x_m, y0, z0), V(it->x_m, y1, z0), V(x0, y1, z0)}, acc);
        fill({V(it->x_m, y0, z0), V(x1, y0, z0), V(x1, y1, z0), V(it->x_m, y1, z0)}, acc * 0.7f);
      }
    }
  }
}

void add_clutter(SceneParams* p, double target_depth_m, double tan_half_fov, uint64_t seed) {
  SeededDraw d(seed);
  p->texture_contrast = 1.0;
  const double near_m = target_depth_m + 0.8;
  const double far_m = std::min(p->backdrop_depth_m - 0.3, near_m + 15.0);
  if (far_m <= near_m) return;  // no room behind the target: texture only
  auto in = [&](double lo, double hi) { return lo + (hi - lo) * d.unit(); };
  auto byte = [&](double lo, double hi) { return static_cast<uint8_t>(in(lo, hi)); };
  const int n = d.in_range(4, 9);
  for (int k = 0; k < n; ++k) {
    ClutterItem c;
    c.depth_m = in(near_m, far_m);
    c.x_m = in(-1.1, 1.1) * c.depth_m * tan_half_fov;
    if (d.chance(0.6)) {
      c.kind = ClutterKind::kBox;
      c.width_m = in(0.25, 1.0);
      c.height_m = in(0.2, 0.9);
      c.length_m = in(0.25, 0.8);
      if (d.chance(0.5))  // cardboard with tape
        c.colour = Bgr{byte(70, 100), byte(110, 150), byte(150, 200)};
      else  // crates, bins, cases
        c.colour = Bgr{byte(20, 230), byte(20, 230), byte(20, 230)};
      c.accent = d.chance(0.5) ? Bgr{170, 200, 215} : Bgr{40, 40, 40};
    } else {
      c.kind = ClutterKind::kPole;
      c.width_m = in(0.04, 0.2);
      c.height_m = in(0.7, 2.5);
      const Bgr colours[] = {{128, 128, 128}, {30, 200, 230}, {40, 40, 200}, {60, 140, 60}};
      c.colour = colours[d.index(4)];
      c.stripes = d.chance(0.5) ? d.in_range(2, 4) : 0;
      c.accent = d.chance(0.5) ? Bgr{235, 235, 235} : Bgr{25, 25, 25};
    }
    p->clutter.push_back(c);
  }
}

void Scene::apply_gain(const cv::Mat& gain_32f) {
  // New buffers, so copies of this Scene (which share pixels) are unaffected.
  cv::Mat g3;
  if (gain_32f.channels() == 1)
    cv::cvtColor(gain_32f, g3, cv::COLOR_GRAY2BGR);
  else
    g3 = gain_32f;
  cv::Mat lit, bg;
  background_bgr_.convertTo(lit, CV_32FC3);
  cv::multiply(lit, g3, lit);
  lit.convertTo(bg, CV_8UC3);
  background_bgr_ = bg;
  cv::Mat light;
  cv::multiply(light_gain_, g3, light);
  light_gain_ = light;
}

cv::Rect Scene::draw_distractors(cv::Mat& frame, double t_s) const {
  cv::Rect touched;
  const double gy = params_.ground_y_m;
  auto px = [&](const Eigen::Vector3d& p, cv::Point* out) {
    Eigen::Vector2d q;
    if (!camera_.project(p, &q)) return false;
    *out = cv::Point(cvRound(q.x() * 16), cvRound(q.y() * 16));  // 4 fractional bits
    return true;
  };
  auto add = [&](const cv::Point& a, int r) {
    const cv::Rect box(a.x / 16 - r - 2, a.y / 16 - r - 2, 2 * r + 5, 2 * r + 5);
    touched = touched.area() ? (touched | box) : box;
  };
  for (const Distractor& d : params_.distractors) {
    cv::Vec3f c(d.colour.b, d.colour.g, d.colour.r);
    c = c.mul(mean_gain_);
    const cv::Scalar colour(c[0], c[1], c[2]);
    const double ppm = camera_.focal_px() / d.depth_m;
    auto thick = [&](double m) { return std::max(1, static_cast<int>(m * ppm)); };
    auto seg = [&](const Eigen::Vector3d& a, const Eigen::Vector3d& b, double w_m,
                   const cv::Scalar& col) {
      cv::Point pa, pb;
      if (!px(a, &pa) || !px(b, &pb)) return;
      cv::line(frame, pa, pb, col, thick(w_m), cv::LINE_AA, 4);
      add(pa, thick(w_m));
      add(pb, thick(w_m));
    };
    if (d.kind == DistractorKind::kWalker) {
      const double x = d.x0_m + d.speed_mps * t_s;
      const double swing = 0.35 * std::sin(2 * kPi * 0.9 * t_s + d.phase_rad);
      const Eigen::Vector3d hip(x, gy - 0.9, d.depth_m), neck(x, gy - 1.45, d.depth_m);
      for (int s = -1; s <= 1; s += 2) {
        const Eigen::Vector3d foot(x + 0.9 * std::sin(s * swing), gy - 0.05, d.depth_m);
        seg(hip, foot, 0.14, colour);
        const Eigen::Vector3d hand(x - 0.6 * std::sin(s * swing), gy - 0.8, d.depth_m);
        seg(neck, hand, 0.09, colour);
      }
      seg(hip, neck, 0.34, colour);
      cv::Point head;
      if (px({x, gy - 1.6, d.depth_m}, &head)) {
        cv::circle(frame, head, thick(0.11) * 16, colour * 1.15, -1, cv::LINE_AA, 4);
        add(head, thick(0.11));
      }
    } else if (d.kind == DistractorKind::kCar) {
      const double x = d.x0_m + d.speed_mps * t_s;
      const double z = d.depth_m;
      std::vector<cv::Point> body(4), cabin(4);
      const double bx[4] = {-2.1, 2.1, 2.1, -2.1}, by[4] = {0.3, 0.3, 1.05, 1.05};
      const double cx[4] = {-1.2, 1.0, 0.6, -0.8}, cy[4] = {1.05, 1.05, 1.5, 1.5};
      bool ok = true;
      for (int k = 0; k < 4; ++k) {
        ok &= px({x + bx[k], gy - by[k], z}, &body[k]);
        ok &= px({x + cx[k], gy - cy[k], z}, &cabin[k]);
      }
      if (!ok) continue;
      cv::fillConvexPoly(frame, cabin, cv::Scalar(60, 50, 45) * 1.0, cv::LINE_AA, 4);
      cv::fillConvexPoly(frame, body, colour, cv::LINE_AA, 4);
      for (int k = 0; k < 4; ++k) {
        add(body[k], 0);
        add(cabin[k], 0);
      }
      for (double wx : {-1.3, 1.3}) {
        cv::Point wc;
        if (px({x + wx, gy - 0.32, z}, &wc)) {
          cv::circle(frame, wc, thick(0.32) * 16, cv::Scalar(25, 25, 25), -1, cv::LINE_AA, 4);
          add(wc, thick(0.32));
        }
      }
    } else {
      const double angle = -0.6 + 0.18 * std::sin(2 * kPi * d.speed_mps * t_s + d.phase_rad);
      const Eigen::Vector3d base(d.x0_m, gy - 3.0, d.depth_m);
      const Eigen::Vector3d tip =
          base + Eigen::Vector3d(2.0 * std::cos(angle), 2.0 * std::sin(angle), 0);
      seg(base, tip, 0.08, cv::Scalar(40, 60, 85));
      for (int k = 1; k <= 4; ++k) {
        const Eigen::Vector3d leaf = base + (tip - base) * (0.25 * k);
        cv::Point lp;
        if (px(leaf + Eigen::Vector3d(0, -0.1, 0), &lp)) {
          cv::circle(frame, lp, thick(0.35) * 16, colour, -1, cv::LINE_AA, 4);
          add(lp, thick(0.35));
        }
      }
    }
  }
  return touched & cv::Rect(0, 0, frame.cols, frame.rows);
}

}  // namespace fbd::sim
