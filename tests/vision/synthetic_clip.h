#pragma once
// Test clips drawn with OpenCV: a textured, spinning disc on a textured
// background, moving on a known path with a contact at a known time (bounce,
// stop, or none), optional rolling shutter, sensor noise and frame-time jitter.
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <functional>
#include <random>
#include <vector>

#include "fbd/vision/object_track.h"

namespace fbd::vision::testing {

struct SyntheticMotion {
  double fps = 240.0;
  int frames = 24;
  double t0_s = 0.0;
  double t_contact_s = 0.05;         // exact, never on a frame time
  cv::Point2d contact_px{80, 80};    // disc centre at the contact
  cv::Point2d v_in_px_s{60, 900};    // velocity reaching the contact
  cv::Point2d v_out_px_s{60, -650};  // leaving it (ignored when rests)
  double g_px_s2 = 0.0;              // downward acceleration on both sides (parabola)
  bool rests = false;                // the disc stops on contact
  double dwell_s = 0.0;  // soft contact: the disc stays on the surface this long, then leaves
  bool moves = true;     // false: the disc sits still all clip
  double spin_rad_s = 6.0;
  double radius_px = 14.0;
  double noise_dn = 0.0;   // Gaussian sensor noise
  double readout_s = 0.0;  // rolling shutter: row r at t + readout·r/H
  double jitter_s = 0.0;   // variable frame rate: uniform jitter of frame times
  int width = 192, height = 144;
  uint32_t seed = 7;
  // Overrides the single-contact path above (several contacts, a rest).
  std::function<cv::Point2d(double t_s)> centre;
};

inline cv::Point2d disc_centre(const SyntheticMotion& m, double t) {
  if (m.centre) return m.centre(t);
  if (!m.moves) return m.contact_px;
  const double s = t - m.t_contact_s;
  const cv::Point2d g(0, 0.5 * m.g_px_s2 * s * s);
  if (s < 0) return m.contact_px + m.v_in_px_s * s + g;
  if (m.rests || s < m.dwell_s) return m.contact_px;
  const double f = s - m.dwell_s;  // in flight again
  return m.contact_px + m.v_out_px_s * f + cv::Point2d(0, 0.5 * m.g_px_s2 * f * f);
}

inline double disc_angle(const SyntheticMotion& m, double t) {
  if (!m.moves || (m.rests && t > m.t_contact_s)) return m.spin_rad_s * std::min(t, m.t_contact_s);
  return m.spin_rad_s * t;
}

// Smooth texture of the disc in its own (rotating) coordinates.
inline double disc_texture(double u, double v) {
  return 128 + 60 * std::sin(0.45 * u) * std::cos(0.38 * v) + 40 * std::sin(0.21 * (u + 2 * v));
}

// Gaussian sensor noise of `sigma_dn` levels on an 8-bit BGR image (cv::theRNG()).
inline void add_sensor_noise(cv::Mat& bgr, double sigma_dn) {
  cv::Mat n(bgr.size(), CV_32FC3);
  cv::randn(n, 0.0, sigma_dn);
  cv::Mat img;
  bgr.convertTo(img, CV_32FC3);
  img += n;
  img.convertTo(bgr, CV_8UC3);
}

inline std::vector<ObjectFrame> make_synthetic_clip(const SyntheticMotion& m) {
  std::mt19937 rng(m.seed);
  cv::theRNG().state = m.seed;
  cv::Mat background(m.height, m.width, CV_8UC3);
  cv::randu(background, 40, 90);
  cv::GaussianBlur(background, background, cv::Size(0, 0), 2.0);
  std::normal_distribution<double> noise(0.0, 1.0);
  std::uniform_real_distribution<double> jitter(-m.jitter_s, m.jitter_s);
  std::vector<ObjectFrame> out;
  for (int k = 0; k < m.frames; ++k) {
    ObjectFrame f;
    f.t_s = m.t0_s + k / m.fps + (k > 0 ? jitter(rng) : 0.0);
    f.bgr = background.clone();
    f.mask = cv::Mat::zeros(m.height, m.width, CV_8UC1);
    for (int y = 0; y < m.height; ++y) {
      const double t_row = f.t_s + m.readout_s * y / m.height;
      const cv::Point2d c = disc_centre(m, t_row);
      const double a = disc_angle(m, t_row);
      const double ca = std::cos(a), sa = std::sin(a);
      if (std::abs(y - c.y) > m.radius_px + 2) continue;
      for (int x = std::max(0, static_cast<int>(c.x - m.radius_px - 2));
           x < std::min(m.width, static_cast<int>(c.x + m.radius_px + 3)); ++x) {
        const double dx = x - c.x, dy = y - c.y;
        const double d = std::hypot(dx, dy);
        const double cover = std::clamp(m.radius_px + 0.5 - d, 0.0, 1.0);
        if (cover <= 0) continue;
        const double u = ca * dx + sa * dy, v = -sa * dx + ca * dy;
        const double val = disc_texture(u, v);
        cv::Vec3b& px = f.bgr.at<cv::Vec3b>(y, x);
        const cv::Vec3d col(0.6 * val, 0.8 * val, std::min(255.0, val + 50));
        for (int ch = 0; ch < 3; ++ch)
          px[ch] = cv::saturate_cast<uchar>(cover * col[ch] + (1 - cover) * px[ch]);
        if (d <= m.radius_px) f.mask.at<uchar>(y, x) = 255;
      }
    }
    if (m.noise_dn > 0) add_sensor_noise(f.bgr, m.noise_dn);
    out.push_back(std::move(f));
  }
  return out;
}

}  // namespace fbd::vision::testing
