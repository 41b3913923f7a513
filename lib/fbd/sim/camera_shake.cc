#include "fbd/sim/camera_shake.h"

#include <cmath>

#include "fbd/core/error.h"
#include "fbd/core/seeded_draw.h"

namespace fbd::sim {
namespace {
constexpr double kTwoPi = 2 * 3.14159265358979323846;
}

CameraShake::CameraShake(double amplitude_px, double half_diagonal_px, uint64_t seed)
    : amplitude_px_(amplitude_px), half_diagonal_px_(half_diagonal_px) {
  if (!(amplitude_px >= 0.0) || !(half_diagonal_px > 0.0))
    throw_input_error("camera shake", "amplitude must be >= 0 and the image not empty",
                      "amplitude_px");
  SeededDraw draw(seed);
  // Frequencies log-uniform in 1–8 Hz; amplitude ∝ 1/f, scaled so the three
  // add up to `total` at most.
  auto waves = [&](double total) {
    Waves w;
    double sum = 0.0;
    for (Wave& v : w) {
      v.freq_hz = std::exp(std::log(8.0) * draw.unit());
      v.phase_rad = kTwoPi * draw.unit();
      v.amplitude = 1.0 / v.freq_hz;
      sum += v.amplitude;
    }
    for (Wave& v : w) v.amplitude *= total / sum;
    return w;
  };
  x_ = waves(amplitude_px);
  y_ = waves(amplitude_px);
  roll_ = waves(0.5 * amplitude_px / half_diagonal_px);
}

double CameraShake::value(const Waves& w, double t_s) {
  double s = 0.0;
  for (const Wave& v : w) s += v.amplitude * std::sin(kTwoPi * v.freq_hz * t_s + v.phase_rad);
  return s;
}

double CameraShake::speed_bound(const Waves& w) {
  double s = 0.0;
  for (const Wave& v : w) s += kTwoPi * v.freq_hz * v.amplitude;
  return s;
}

ShakeOffset CameraShake::at(double t_s) const {
  if (!active()) return {};
  return {value(x_, t_s), value(y_, t_s), value(roll_, t_s)};
}

double CameraShake::max_displacement_px() const {
  return std::sqrt(2.0) * amplitude_px_ + 0.5 * amplitude_px_;
}

double CameraShake::max_speed_px_per_s() const {
  return std::hypot(speed_bound(x_), speed_bound(y_)) + half_diagonal_px_ * speed_bound(roll_);
}

}  // namespace fbd::sim
