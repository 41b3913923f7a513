#include "fbd/sim/renderer.h"

#include <Eigen/LU>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <random>

#include "fbd/core/error.h"
#include "fbd/core/math_constants.h"

namespace fbd::sim {

struct VideoRenderer::Primitive {
  enum Kind { kBody, kCapsule, kShadow } kind = kBody;
  const ObjectSpec* spec = nullptr;
  bool in_mask = false;
  int body = -1;  // trajectory body index of a kBody primitive
  cv::Rect bbox;  // pixels that may be covered
  // Body: pixel offset from the centre → world metres, then unsquash and unrotate.
  Eigen::Vector2d centre_px = Eigen::Vector2d::Zero();
  Eigen::Matrix2d px_to_m = Eigen::Matrix2d::Identity();
  double px_per_m = 1.0;
  double cos_r = 1.0, sin_r = 0.0, stretch = 1.0, squash = 1.0;
  // Capsule: segment and radius in pixels. Shadow: ellipse semi-axes in pixels.
  Eigen::Vector2d a_px = Eigen::Vector2d::Zero(), b_px = Eigen::Vector2d::Zero();
  double radius_px = 1.0;
  double rx_px = 1.0, ry_px = 1.0, opacity = 0.0;
  cv::Vec3f colour{0, 0, 0};
};

namespace {

using Prim = VideoRenderer::Primitive;

cv::Vec3f to_vec(const Bgr& c) {
  return cv::Vec3f(c.b, c.g, c.r);
}

float cell_hash(int a, int b) {
  uint64_t h = splitmix64((static_cast<uint64_t>(static_cast<uint32_t>(a)) << 32) ^
                          static_cast<uint32_t>(b));
  return static_cast<float>(h >> 40) * (1.0f / 16777216.0f);
}

cv::Rect clip_rect(double x0, double y0, double x1, double y1, int w, int h) {
  const int a = std::max(0, static_cast<int>(std::floor(x0)));
  const int b = std::max(0, static_cast<int>(std::floor(y0)));
  const int c = std::min(w, static_cast<int>(std::ceil(x1)) + 1);
  const int d = std::min(h, static_cast<int>(std::ceil(y1)) + 1);
  if (c <= a || d <= b) return {};
  return {a, b, c - a, d - b};
}

// Colour of a body at body-frame point (a, b) (metres, rotated with the body)
// with world-frame offset (qx, qy) used for the fixed light direction.
cv::Vec3f body_colour(const ObjectSpec& s, double a, double b, double qx, double qy) {
  const cv::Vec3f base = to_vec(s.base_colour), accent = to_vec(s.accent_colour);
  cv::Vec3f c = base;
  double shade = 1.0;
  if (s.shape == Shape::kSphere) {
    const double r = s.radius_m();
    const double x = a / r, y = b / r;
    const double nx = qx / r, ny = qy / r;
    const double nz = std::sqrt(std::max(0.0, 1.0 - nx * nx - ny * ny));
    // Light from the upper left, toward the camera.
    const double diffuse = std::max(0.0, -0.4 * nx - 0.55 * ny + 0.73 * nz);
    shade = 0.45 + 0.65 * diffuse;
    switch (s.pattern) {
      case Pattern::kSeams: {
        const double w = 0.05;
        const double d3 = std::abs(std::abs(x) - 0.6 * (1.0 - 0.5 * y * y));
        if (std::abs(x) < w || std::abs(y) < w || d3 < w) c = accent;
        break;
      }
      case Pattern::kCurvedSeam:
        if (std::abs(y - 0.55 * std::sin(2.4 * x)) < 0.08) c = accent;
        break;
      case Pattern::kLogo:
        if (std::hypot(x - 0.4, y + 0.25) < 0.22) c = accent;
        break;
      case Pattern::kHalves:
        c = y > 0.0 ? accent : base;
        if (std::abs(y) < 0.06) c = cv::Vec3f(235, 235, 235);
        break;
      case Pattern::kPores:
        if (cell_hash(static_cast<int>(std::floor(x * 7)), static_cast<int>(std::floor(y * 7))) >
            0.82)
          c = accent;
        break;
      case Pattern::kRing: {
        const double rr = std::hypot(x, y);
        c = (rr > 0.78 && rr < 0.86) ? accent : base;
        if (std::abs(std::atan2(y, x) - 0.7) < 0.2) c = accent;  // a bright clip
        break;
      }
      default:
        break;
    }
    // Specular highlight.
    const double spec =
        std::max(0.0, 1.0 - 7.0 * ((nx + 0.35) * (nx + 0.35) + (ny + 0.45) * (ny + 0.45)));
    return c * static_cast<float>(shade) +
           cv::Vec3f(255, 255, 255) * static_cast<float>(0.35 * spec * spec);
  }
  const Eigen::Vector2d h = s.half_extents_m();
  const double x = a / h.x(), y = b / h.y();
  if (s.shape == Shape::kCylinder)
    shade = 0.6 + 0.45 * std::sqrt(std::max(0.0, 1.0 - y * y)) - 0.15 * y;
  else
    shade = 0.95 - 0.1 * (qy / h.y());
  switch (s.pattern) {
    case Pattern::kWoodGrain: {
      const double g = std::sin(y * 9.0 + 1.5 * std::sin(x * 4.0 + y * 2.0));
      c = g > 0.55 ? accent : base;
      if (x > 0.85) c = accent * 0.9f;  // end grain marks one end
      break;
    }
    case Pattern::kLabel:
      if (std::abs(x + 0.1) < 0.35) c = accent;
      if (std::abs(x + 0.1) < 0.35 && std::abs(y - 0.2) < 0.12) c = cv::Vec3f(240, 240, 240);
      break;
    case Pattern::kMetallic:
      if (std::abs(y + 0.35) < 0.2) c = accent;
      break;
    case Pattern::kCover:
      if (std::abs(x) > 0.9 || std::abs(y) > 0.8)
        c = accent;
      else if (x < -0.2 && y < -0.1)
        c = accent * 0.8f;
      break;
    case Pattern::kSole:
      if (y > 0.45)
        c = accent;
      else if (y < -0.2 && std::fmod(std::abs(x + 2.0), 0.25) < 0.08 && x > -0.3)
        c = accent;
      break;
    case Pattern::kLogo:
      if (std::hypot(x - 0.5, y + 0.3) < 0.3) c = accent;
      break;
    case Pattern::kPores:
      if (cell_hash(static_cast<int>(std::floor(a / 0.012)),
                    static_cast<int>(std::floor(b / 0.012))) > 0.8)
        c = accent;
      break;
    default:
      if (x > 0.6 && y < -0.5) c = accent;  // a corner mark shows rotation
      break;
  }
  // Darker rim at the edges.
  if (std::min(1.0 - std::abs(x), 1.0 - std::abs(y)) < 0.08) shade *= 0.75;
  return c * static_cast<float>(shade);
}

// Signed distance in metres to a body's outline at body-frame point (a, b).
double body_sdf(const ObjectSpec& s, double a, double b) {
  if (s.shape == Shape::kSphere) {
    const double r = s.radius_m(), rr = std::hypot(a, b);
    if (s.pattern == Pattern::kRing) return std::abs(rr - 0.77 * r) - 0.23 * r;
    return rr - r;
  }
  const Eigen::Vector2d h = s.half_extents_m();
  const double round = s.shape == Shape::kCylinder ? 0.3 * h.y() : 0.05 * std::min(h.x(), h.y());
  const double dx = std::abs(a) - (h.x() - round), dy = std::abs(b) - (h.y() - round);
  const double out = std::hypot(std::max(dx, 0.0), std::max(dy, 0.0));
  return out + std::min(std::max(dx, dy), 0.0) - round;
}

// Coverage and colour of one primitive at pixel centre (u, v).
bool shade_pixel(const Prim& p, double u, double v, cv::Vec3f* colour, float* alpha) {
  if (p.kind == Prim::kBody) {
    const Eigen::Vector2d q = p.px_to_m * (Eigen::Vector2d(u, v) - p.centre_px);
    const double qx = q.x() / p.stretch, qy = q.y() / p.squash;
    const double a = p.cos_r * qx + p.sin_r * qy, b = -p.sin_r * qx + p.cos_r * qy;
    const double sd_px = body_sdf(*p.spec, a, b) * p.px_per_m;
    const double cov = std::clamp(0.5 - sd_px, 0.0, 1.0);
    if (cov <= 0.0) return false;
    *alpha = static_cast<float>(cov);
    *colour = body_colour(*p.spec, a, b, qx, qy);
    return true;
  }
  if (p.kind == Prim::kCapsule) {
    const Eigen::Vector2d pt(u, v), ab = p.b_px - p.a_px;
    const double t = std::clamp((pt - p.a_px).dot(ab) / std::max(ab.squaredNorm(), 1e-9), 0.0, 1.0);
    const double d = (pt - p.a_px - t * ab).norm();
    const double cov = std::clamp(p.radius_px + 0.5 - d, 0.0, 1.0);
    if (cov <= 0.0) return false;
    const double rel = std::min(d / std::max(p.radius_px, 0.5), 1.0);
    *alpha = static_cast<float>(cov);
    *colour = p.colour * static_cast<float>(0.7 + 0.3 * std::sqrt(1.0 - rel * rel));
    return true;
  }
  const double du = (u - p.centre_px.x()) / p.rx_px, dv = (v - p.centre_px.y()) / p.ry_px;
  const double rr = du * du + dv * dv;
  if (rr >= 1.0) return false;
  *alpha = static_cast<float>(p.opacity * (1.0 - rr) * (1.0 - rr));
  *colour = cv::Vec3f(0, 0, 0);
  return true;
}

struct Span {
  int x0, x1;  // columns [x0, x1)
  const Prim* prim;
};

// Columns of row v that primitive p may cover; false when it misses the row.
bool row_span(const Prim& p, int v, int* x0, int* x1) {
  if (v < p.bbox.y || v >= p.bbox.br().y) return false;
  *x0 = p.bbox.x;
  *x1 = p.bbox.br().x;
  if (p.kind != Prim::kCapsule) return true;
  // A slanted limb covers far less than its bounding box on each row.
  const double r = p.radius_px + 1.0;
  const double ay = p.a_px.y(), by = p.b_px.y(), dy = by - ay;
  double t0 = 0.0, t1 = 1.0;
  if (std::abs(dy) > 1e-9) {
    const double ta = (v - r - ay) / dy, tb = (v + r - ay) / dy;
    t0 = std::max(0.0, std::min(ta, tb));
    t1 = std::min(1.0, std::max(ta, tb));
    if (t0 > t1) return false;
  }
  const double xa = p.a_px.x() + t0 * (p.b_px.x() - p.a_px.x());
  const double xb = p.a_px.x() + t1 * (p.b_px.x() - p.a_px.x());
  *x0 = std::max(*x0, static_cast<int>(std::floor(std::min(xa, xb) - r)));
  *x1 = std::min(*x1, static_cast<int>(std::ceil(std::max(xa, xb) + r)) + 1);
  return *x1 > *x0;
}

}  // namespace

VideoRenderer::VideoRenderer(const Scene& scene, const CameraModel& camera, Trajectory trajectory,
                             const RenderConfig& config, Rng rng)
    : scene_(scene), camera_(camera), trajectory_(std::move(trajectory)), config_(config) {
  if (!(config.exposure_s >= 0.0)) throw_input_error("render config", "must be >= 0", "exposure_s");
  if (config.exposure_samples < 1)
    throw_input_error("render config", "must be >= 1", "exposure_samples");
  if (config.band_rows < 1) throw_input_error("render config", "must be >= 1", "band_rows");
  if (config.read_noise_dn < 0 || config.shot_noise_dn < 0)
    throw_input_error("render config", "noise levels must be >= 0", "read_noise_dn");
  if (scene.background_bgr().cols != camera.width_px() ||
      scene.background_bgr().rows != camera.height_px())
    throw_input_error("renderer", "scene was rendered for a different camera size", "scene");
  if (!(config.shake_px >= 0.0)) throw_input_error("render config", "must be >= 0", "shake_px");
  out_w_ = camera.width_px();
  out_h_ = camera.height_px();
  if (config.shake_px > 0.0) {
    // The steady view gets a margin the shake can reveal: a wider camera with
    // the same focal length and principal point, and its scene drawn again.
    shake_ = CameraShake(config.shake_px, 0.5 * std::hypot(out_w_, out_h_), config.shake_seed);
    margin_px_ = static_cast<int>(std::ceil(shake_.max_displacement_px())) + 2;
    CameraOptions wide = camera.options();
    wide.width_px += 2 * margin_px_;
    wide.height_px += 2 * margin_px_;
    wide.hfov_deg =
        2.0 * std::atan(std::tan(0.5 * wide.hfov_deg * kPi / 180.0) * wide.width_px / out_w_) *
        180.0 / kPi;
    camera_ = CameraModel(wide);
    scene_ = Scene(scene.params(), camera_);
    const double exposure_px = shake_.max_speed_px_per_s() * config.exposure_s;
    shake_samples_ =
        config.motion_blur ? std::clamp(static_cast<int>(std::ceil(exposure_px / 0.5)), 1, 4) : 1;
  }
  const int w = camera_.width_px(), h = camera_.height_px();

  if (camera.options().zoom > 1.0 && config.telescope_vignette > 0.0) {
    cv::Mat vignette(h, w, CV_32FC1);
    const double rmax2 = 0.25 * (double(out_w_) * out_w_ + double(out_h_) * out_h_);
    for (int v = 0; v < h; ++v)
      for (int u = 0; u < w; ++u) {
        const double du = u - camera_.cx_px(), dv = v - camera_.cy_px();
        vignette.at<float>(v, u) =
            static_cast<float>(1.0 - config.telescope_vignette * (du * du + dv * dv) / rmax2);
      }
    scene_.apply_gain(vignette);
  }
  if (camera.options().zoom > 1.0 && config.telescope_blur_px > 0.0) {
    cv::Mat blurred;
    cv::GaussianBlur(scene_.background_bgr(), blurred, cv::Size(0, 0), config.telescope_blur_px);
    blurred_background_ = blurred;
  }

  noise_seed_ = rng();
  if (config.sensor_noise) {
    noise_table_.resize(1 << 20);
    std::normal_distribution<float> normal(0.0f, 1.0f);
    for (float& x : noise_table_) x = normal(rng);
    double iso = 1.0;
    if (config.noise_follows_light) iso = 1.0 / std::clamp(scene.params().lighting.gain, 0.3, 3.0);
    for (int i = 0; i < 256; ++i)
      noise_sigma_[i] = static_cast<float>(
          iso * std::sqrt(config.read_noise_dn * config.read_noise_dn + config.shot_noise_dn * i));
  }
  acc_colour_ = cv::Mat::zeros(h, w, CV_32FC3);
  acc_alpha_ = cv::Mat::zeros(h, w, CV_32FC1);
  background_view_ = scene_.background_bgr()(cv::Rect(margin_px_, margin_px_, out_w_, out_h_));
}

double VideoRenderer::row_offset_s(double row, double t_s) const {
  if (!shake_.active()) return camera_.row_time_offset_s(row);
  // A steady row is seen on the output row it is shaken to, and exposed then.
  const double readout = camera_.options().readout_s;
  const double v = row - margin_px_;
  return readout * (v + shake_.at(t_s + readout * v / out_h_).dy_px) / out_h_;
}

void VideoRenderer::primitives_at(double t_s, std::vector<Primitive>* out) const {
  out->clear();
  const int w = camera_.width_px(), h = camera_.height_px();
  const double gy = trajectory_.ground_y_m();
  // Far bodies first so near ones cover them.
  std::vector<std::pair<double, int>> order;
  std::vector<Pose> poses(trajectory_.body_count());
  for (int i = 0; i < trajectory_.body_count(); ++i) {
    poses[i] = trajectory_.pose(t_s, i);
    order.emplace_back(-poses[i].position_m.z(), i);
  }
  std::sort(order.begin(), order.end());

  if (config_.cast_shadow) {
    for (int i = 0; i < trajectory_.body_count(); ++i) {
      const Pose& pose = poses[i];
      if (!pose.visible) continue;
      const ObjectSpec& spec = trajectory_.body(i);
      const double half_w =
          spec.shape == Shape::kSphere ? spec.radius_m() : spec.half_extents_m().x();
      const double height = std::max(0.0, trajectory_.clearance_m(t_s, i));
      Eigen::Vector2d c, front;
      const Eigen::Vector3d foot(pose.position_m.x(), gy, pose.position_m.z());
      if (!camera_.project(foot, &c) ||
          !camera_.project(foot + Eigen::Vector3d(0, 0, half_w), &front))
        continue;
      Prim p;
      p.kind = Prim::kShadow;
      p.centre_px = c;
      const double spread = 1.0 + 1.5 * height;
      p.rx_px = std::max(1.0, camera_.focal_px() / pose.position_m.z() * half_w * 1.1 * spread);
      p.ry_px = std::max(0.7, std::abs(front.y() - c.y()) * 1.4 * spread);
      p.opacity = 0.5 * std::exp(-height / 0.25);
      p.bbox = clip_rect(c.x() - p.rx_px, c.y() - p.ry_px, c.x() + p.rx_px, c.y() + p.ry_px, w, h);
      if (p.bbox.area() > 0 && p.opacity > 0.01) out->push_back(p);
    }
  }

  for (const auto& [neg_z, i] : order) {
    (void)neg_z;
    const Pose& pose = poses[i];
    if (!pose.visible || pose.position_m.z() <= 0.05) continue;
    const ObjectSpec& spec = trajectory_.body(i);
    // Which human motion (if any) this body belongs to, looked up per body so a
    // trajectory that combines several motions still draws each limb.
    const HumanMotionSpec* human = nullptr;
    if (pose.has_anchor)
      for (const HumanMotionSpec& m : human_motions())
        if (m.striker.name == spec.name) human = &m;
    const MotionKind motion = human ? human->kind : MotionKind::kFreeFall;
    const ObjectSpec& limb = human ? human->limb : spec;
    const double ppm = camera_.focal_px() / camera_.world_to_camera(pose.position_m).z();
    auto capsule = [&](const Eigen::Vector3d& a, const Eigen::Vector3d& b, double r_m,
                       const cv::Vec3f& colour) {
      Prim p;
      p.kind = Prim::kCapsule;
      if (!camera_.project(a, &p.a_px) || !camera_.project(b, &p.b_px)) return;
      p.radius_px = std::max(0.5, r_m * ppm);
      p.colour = colour;
      const double r = p.radius_px + 1.0;
      p.bbox = clip_rect(std::min(p.a_px.x(), p.b_px.x()) - r, std::min(p.a_px.y(), p.b_px.y()) - r,
                         std::max(p.a_px.x(), p.b_px.x()) + r, std::max(p.a_px.y(), p.b_px.y()) + r,
                         w, h);
      if (p.bbox.area() > 0) out->push_back(p);
    };
    const double cr = std::cos(pose.roll_rad), sr = std::sin(pose.roll_rad);
    const cv::Vec3f skin(120, 150, 200);
    if (motion == MotionKind::kWalking) {
      // Leg from the hip to the top of the shoe's heel.
      const double la = 0.0, lb = -spec.half_extents_m().y();
      const Eigen::Vector3d ankle =
          pose.position_m + Eigen::Vector3d(la * cr - lb * sr, la * sr + lb * cr, 0);
      capsule(pose.anchor_m, ankle, 0.5 * limb.size_m.y(), to_vec(limb.base_colour));
    }
    if (motion == MotionKind::kHammer) {
      const double dir = pose.position_m.x() > pose.anchor_m.x() ? 1.0 : -1.0;
      capsule(pose.anchor_m, pose.anchor_m + Eigen::Vector3d(-0.28 * dir, -0.22, 0.02), 0.04,
              cv::Vec3f(90, 70, 60));
      capsule(pose.anchor_m, pose.position_m, 0.5 * limb.size_m.y(), to_vec(limb.base_colour));
    }
    Prim p;
    p.kind = Prim::kBody;
    p.spec = &spec;
    p.in_mask = true;
    p.body = i;
    if (!camera_.project(pose.position_m, &p.centre_px)) continue;
    const Eigen::Matrix2d J = camera_.local_jacobian(pose.position_m);
    p.px_to_m = J.inverse();
    p.px_per_m = std::sqrt(std::abs(J.determinant()));
    p.cos_r = cr;
    p.sin_r = sr;
    p.squash = pose.squash;
    p.stretch = pose.stretch();
    const double bound_m =
        (spec.shape == Shape::kSphere ? spec.radius_m() : spec.half_extents_m().norm()) *
        std::max(p.stretch, 1.0);
    const double bound_px = bound_m * J.norm() + 1.5;
    p.bbox = clip_rect(p.centre_px.x() - bound_px, p.centre_px.y() - bound_px,
                       p.centre_px.x() + bound_px, p.centre_px.y() + bound_px, w, h);
    if (p.bbox.area() > 0) out->push_back(p);
    if (motion == MotionKind::kHammer)
      capsule(pose.anchor_m, pose.anchor_m, 0.045, skin);  // the fist over the handle
  }
}

RenderedFrame VideoRenderer::render(double t_s) {
  RenderedFrame frame;
  render_into(t_s, &frame);
  return frame;
}

void VideoRenderer::render_into(double t_s, RenderedFrame* out) {
  if (shake_.active()) {
    render_steady(t_s, &steady_);
    apply_shake(t_s, out);
  } else {
    render_steady(t_s, out);
  }
  if (config_.sensor_noise) add_noise(out->bgr, t_s);
}

void VideoRenderer::render_steady(double t_s, RenderedFrame* out) {
  const int w = camera_.width_px(), h = camera_.height_px();
  out->t_s = t_s;
  const cv::Mat& background =
      blurred_background_.empty() ? scene_.background_bgr() : blurred_background_;
  background.copyTo(out->bgr);
  out->mask.create(h, w, CV_8UC1);
  out->mask.setTo(0);
  const bool keep_cover = shake_.active();  // the shake warps coverage, not the 0.5 cut
  if (keep_cover) {
    steady_cover_.create(h, w, CV_32FC1);
    steady_cover_.setTo(0);
    steady_labels_.create(h, w, CV_8UC1);
    steady_labels_.setTo(0);
  }

  const double readout = config_.rolling_shutter ? camera_.options().readout_s : 0.0;
  const double exposure = config_.exposure_s;
  const int samples = config_.motion_blur ? config_.exposure_samples : 1;
  if (config_.distractors && scene_.has_distractors())
    scene_.draw_distractors(out->bgr, t_s + 0.5 * readout + 0.5 * exposure);

  // Rows the moving parts can reach during this frame.
  std::vector<Primitive> prims;
  cv::Rect reach;
  double span = readout + (config_.motion_blur ? exposure : 0.0);
  double start = t_s;
  if (shake_.active()) {
    // The margin's rows (and the shake) reach a little before and after.
    const double early = readout * (margin_px_ + shake_.amplitude_px()) / out_h_;
    start -= early;
    span += 2 * early;
  }
  for (int k = 0; k <= 4; ++k) {
    primitives_at(start + span * k / 4.0 + (config_.motion_blur ? 0.0 : 0.5 * exposure), &prims);
    for (const Primitive& p : prims) reach = reach.area() ? (reach | p.bbox) : p.bbox;
  }
  out->bbox = cv::Rect();
  out->target_visible = false;
  if (reach.area() == 0) return;
  const int pad = 3;
  reach = cv::Rect(reach.x - pad, reach.y - pad, reach.width + 2 * pad, reach.height + 2 * pad) &
          cv::Rect(0, 0, w, h);

  const int band = readout > 0.0 ? config_.band_rows : h;
  const float weight = 1.0f / samples;
  cv::Rect touched;
  std::vector<Span> active;
  for (int r0 = reach.y - reach.y % band; r0 < reach.br().y; r0 += band) {
    const int r1 = std::min(r0 + band, h);
    const double t_row = t_s + row_offset_s(0.5 * (r0 + r1 - 1), t_s) * (readout > 0 ? 1 : 0);
    for (int j = 0; j <= samples; ++j) {
      // j < samples: exposure samples; j == samples: the sharp mask sample.
      const bool mask_pass = j == samples;
      const double t = mask_pass || !config_.motion_blur ? t_row + 0.5 * exposure
                                                         : t_row + exposure * (j + 0.5) / samples;
      primitives_at(t, &prims);
      cv::Rect area;
      for (const Primitive& p : prims) {
        if (mask_pass && !p.in_mask) continue;
        area = area.area() ? (area | p.bbox) : p.bbox;
      }
      area &= cv::Rect(0, r0, w, r1 - r0);
      if (area.area() == 0) continue;
      if (!mask_pass) touched = touched.area() ? (touched | area) : area;
      for (int v = area.y; v < area.br().y; ++v) {
        // Only the columns some primitive can cover on this row.
        active.clear();
        for (const Primitive& p : prims) {
          if (mask_pass && !p.in_mask) continue;
          int x0, x1;
          if (row_span(p, v, &x0, &x1)) active.push_back({x0, x1, &p});
        }
        if (active.empty()) continue;
        std::sort(active.begin(), active.end(),
                  [](const Span& a, const Span& b) { return a.x0 < b.x0; });
        cv::Vec3f* acc_c = acc_colour_.ptr<cv::Vec3f>(v);
        float* acc_a = acc_alpha_.ptr<float>(v);
        uint8_t* mask = out->mask.ptr<uint8_t>(v);
        float* cover = keep_cover ? steady_cover_.ptr<float>(v) : nullptr;
        uint8_t* labels = keep_cover ? steady_labels_.ptr<uint8_t>(v) : nullptr;
        int done = -1;  // last column already shaded on this row
        for (const Span& span : active) {
          for (int u = std::max(span.x0, done + 1); u < span.x1; ++u) {
            cv::Vec3f c(0, 0, 0);
            float a = 0.0f;
            bool hit = false;
            uint8_t label = 0;  // the body that covers most of the pixel, nearer on ties
            float label_alpha = 0.0f;
            // Back to front, in the primitives' drawing order.
            for (const Primitive& p : prims) {
              if (mask_pass && !p.in_mask) continue;
              if (!p.bbox.contains(cv::Point(u, v))) continue;
              cv::Vec3f pc;
              float pa;
              if (!shade_pixel(p, u, v, &pc, &pa)) continue;
              c = c * (1.0f - pa) + pc * pa;
              a = a * (1.0f - pa) + pa;
              hit = true;
              if (mask_pass && pa >= label_alpha) {
                label_alpha = pa;
                label = static_cast<uint8_t>(std::clamp(p.body + 1, 1, 255));
              }
            }
            if (!hit) continue;
            if (mask_pass) {
              if (a >= 0.5f) mask[u] = label;
              if (cover) {
                cover[u] = a;
                labels[u] = label;
              }
            } else {
              acc_c[u] += c * weight;
              acc_a[u] += a * weight;
            }
          }
          done = std::max(done, span.x1 - 1);
        }
      }
    }
  }

  if (touched.area() > 0) {
    for (int v = touched.y; v < touched.br().y; ++v) {
      cv::Vec3f* acc_c = acc_colour_.ptr<cv::Vec3f>(v);
      float* acc_a = acc_alpha_.ptr<float>(v);
      const cv::Vec3f* light = scene_.light_gain().ptr<cv::Vec3f>(v);
      cv::Vec3b* px = out->bgr.ptr<cv::Vec3b>(v);
      for (int u = touched.x; u < touched.br().x; ++u) {
        const float a = std::min(acc_a[u], 1.0f);
        if (a > 0.0f) {
          const cv::Vec3f bg(px[u][0], px[u][1], px[u][2]);
          const cv::Vec3f c = bg * (1.0f - a) + acc_c[u].mul(light[u]);
          px[u] = cv::Vec3b(cv::saturate_cast<uint8_t>(c[0]), cv::saturate_cast<uint8_t>(c[1]),
                            cv::saturate_cast<uint8_t>(c[2]));
        }
        acc_c[u] = cv::Vec3f(0, 0, 0);
        acc_a[u] = 0.0f;
      }
    }
    if (!blurred_background_.empty()) {
      const int bp = 1 + static_cast<int>(std::ceil(3 * config_.telescope_blur_px));
      const cv::Rect roi = cv::Rect(touched.x - bp, touched.y - bp, touched.width + 2 * bp,
                                    touched.height + 2 * bp) &
                           cv::Rect(0, 0, w, h);
      cv::Mat patch = out->bgr(roi).clone();
      cv::GaussianBlur(patch, patch, cv::Size(0, 0), config_.telescope_blur_px);
      patch.copyTo(out->bgr(roi));
    }
    out->bbox = cv::boundingRect(out->mask(reach));
    if (out->bbox.area() > 0) {
      out->bbox.x += reach.x;
      out->bbox.y += reach.y;
      out->target_visible = true;
    }
  }
}

void VideoRenderer::apply_shake(double t_s, RenderedFrame* out) {
  const int w = out_w_, h = out_h_, m = margin_px_;
  const double readout = config_.rolling_shutter ? camera_.options().readout_s : 0.0;
  const double exposure = config_.exposure_s;
  const double cx = 0.5 * (w - 1), cy = 0.5 * (h - 1);
  out->t_s = t_s;
  map_x_.create(h, w, CV_32FC1);
  map_y_.create(h, w, CV_32FC1);
  // Where each output pixel looks in the steady view, output row v exposed
  // from t_s + readout·v/h, at `into` of the way through the exposure.
  auto fill_maps = [&](double into) {
    for (int v = 0; v < h; ++v) {
      const ShakeOffset s = shake_.at(t_s + readout * v / h + into * exposure);
      const double c = std::cos(s.roll_rad), sn = std::sin(s.roll_rad);
      const double ry = v - cy - s.dy_px;
      float* mx = map_x_.ptr<float>(v);
      float* my = map_y_.ptr<float>(v);
      for (int u = 0; u < w; ++u) {
        const double rx = u - cx - s.dx_px;
        mx[u] = static_cast<float>(c * rx + sn * ry + cx + m);
        my[u] = static_cast<float>(-sn * rx + c * ry + cy + m);
      }
    }
  };
  // The mask at mid-exposure: the steady coverage warped like the image and
  // cut at 0.5 as without shake, labelled by the nearest covered steady pixel.
  fill_maps(0.5);
  cv::remap(steady_cover_, warped_cover_, map_x_, map_y_, cv::INTER_LINEAR, cv::BORDER_CONSTANT,
            cv::Scalar(0));
  out->mask.create(h, w, CV_8UC1);
  const int sw = steady_labels_.cols, sh = steady_labels_.rows;
  auto label_at = [&](int x, int y) -> uint8_t {
    return x >= 0 && y >= 0 && x < sw && y < sh ? steady_labels_.at<uint8_t>(y, x) : 0;
  };
  for (int v = 0; v < h; ++v) {
    const float* mx = map_x_.ptr<float>(v);
    const float* my = map_y_.ptr<float>(v);
    const float* cov = warped_cover_.ptr<float>(v);
    uint8_t* dst = out->mask.ptr<uint8_t>(v);
    for (int u = 0; u < w; ++u) {
      dst[u] = 0;
      if (cov[u] < 0.5f) continue;
      uint8_t label =
          label_at(static_cast<int>(std::lround(mx[u])), static_cast<int>(std::lround(my[u])));
      const int x0 = static_cast<int>(std::floor(mx[u])), y0 = static_cast<int>(std::floor(my[u]));
      for (int k = 0; k < 4 && label == 0; ++k) label = label_at(x0 + (k & 1), y0 + (k >> 1));
      dst[u] = label;
    }
  }
  if (shake_samples_ == 1) {
    cv::remap(steady_.bgr, out->bgr, map_x_, map_y_, cv::INTER_LINEAR, cv::BORDER_REPLICATE);
  } else {
    warp_sum_.create(h, w, CV_32FC3);
    warp_sum_.setTo(0);
    for (int j = 0; j < shake_samples_; ++j) {
      fill_maps((j + 0.5) / shake_samples_);
      cv::remap(steady_.bgr, warped_, map_x_, map_y_, cv::INTER_LINEAR, cv::BORDER_REPLICATE);
      cv::accumulate(warped_, warp_sum_);
    }
    warp_sum_.convertTo(out->bgr, CV_8UC3, 1.0 / shake_samples_);
  }
  out->bbox = cv::boundingRect(out->mask);
  out->target_visible = out->bbox.area() > 0;
}

void VideoRenderer::add_noise(cv::Mat& bgr, double t_s) const {
  uint64_t bits;
  std::memcpy(&bits, &t_s, sizeof bits);
  const size_t mask = noise_table_.size() - 1;
  size_t idx = splitmix64(noise_seed_ ^ bits) & mask;
  const float* table = noise_table_.data();
  for (int v = 0; v < bgr.rows; ++v) {
    uint8_t* p = bgr.ptr<uint8_t>(v);
    const int n = bgr.cols * 3;
    for (int i = 0; i < n; ++i) {
      const float x = p[i] + noise_sigma_[p[i]] * table[idx];
      idx = (idx + 1) & mask;
      p[i] = static_cast<uint8_t>(std::clamp(x + 0.5f, 0.0f, 255.0f));
    }
  }
}

}  // namespace fbd::sim
