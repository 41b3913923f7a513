#pragma once
// Handheld shake: a smooth random motion of the whole image, as a phone held
// in the hand gives — a translation and a small roll about the image centre,
// each a sum of three sinusoids of 1–8 Hz with random phases, the slower ones
// larger (hand tremor and sway). Deterministic per seed.
#include <array>
#include <cstdint>

namespace fbd::sim {

// Where the steady image lands at one instant: a point p of the steady
// image is seen at R(roll) (p - centre) + centre + (dx, dy).
struct ShakeOffset {
  double dx_px = 0.0, dy_px = 0.0, roll_rad = 0.0;
};

class CameraShake {
 public:
  CameraShake() = default;  // a still camera
  // `amplitude_px`: the largest translation along each axis; the roll moves
  // the image corners (`half_diagonal_px` from the centre) by at most half of it.
  CameraShake(double amplitude_px, double half_diagonal_px, uint64_t seed);

  bool active() const { return amplitude_px_ > 0.0; }
  double amplitude_px() const { return amplitude_px_; }
  ShakeOffset at(double t_s) const;
  // Bounds over all times and pixels within half_diagonal_px of the centre.
  double max_displacement_px() const;
  double max_speed_px_per_s() const;

 private:
  struct Wave {
    double amplitude = 0.0, freq_hz = 0.0, phase_rad = 0.0;
  };
  using Waves = std::array<Wave, 3>;
  static double value(const Waves& w, double t_s);
  static double speed_bound(const Waves& w);

  double amplitude_px_ = 0.0;
  double half_diagonal_px_ = 0.0;
  Waves x_{}, y_{}, roll_{};
};

}  // namespace fbd::sim
