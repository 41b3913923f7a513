#pragma once
// A point's motion on each side of a contact and where the two motions meet:
// the fit shared by the coarse stage (scoring frame splits) and the fine
// stage (timing each followed point).
#include <opencv2/core.hpp>

#include <array>
#include <functional>
#include <string>
#include <vector>

namespace fbd::vision {

// How a point's motion on each side of the contact is modelled:
// - linear: a line per side (the study's choice);
// - quadratic: a parabola per side;
// - shared: parabolas with one acceleration for both sides. A contact is an
//   impulse: it changes the velocity at once while gravity (or a swing's
//   steady pull) acts the same before and after, so free flight is fitted
//   exactly with one unknown fewer than two parabolas, and the two paths
//   meet at a single time (their difference is linear in time).
// - auto: shared on the centroid track, linear on the flow track, where the
//   shared fit's extra parameter amplifies per-pixel flow noise.
enum class FitModel { kAuto, kLinear, kQuadratic, kShared };
std::string to_string(FitModel model);
FitModel parse_fit_model(const std::string& name);  // auto, linear, quadratic, shared

// x(τ), y(τ) as polynomials of degree ≤ 2 in τ (time from a reference).
struct Path {
  std::array<double, 3> x{}, y{};
  cv::Point2d at(double tau) const {
    return {x[0] + tau * (x[1] + tau * x[2]), y[0] + tau * (y[1] + tau * y[2])};
  }
  cv::Point2d velocity(double tau) const { return {x[1] + 2 * x[2] * tau, y[1] + 2 * y[2] * tau}; }
};

// Least-squares path of `degree` (1 or 2) through (tau, p); false when singular.
bool fit_path(const std::vector<double>& tau, const std::vector<cv::Point2d>& p, int degree,
              Path* path);

// Least-squares path with a known acceleration (px/s²): only the position
// and velocity are fitted. Needs two samples; false when singular.
bool fit_path_with_acceleration(const std::vector<double>& tau, const std::vector<cv::Point2d>& p,
                                const cv::Point2d& accel, Path* path);

// The incoming motion of a contact the body rests after: a parabola when the
// frames allow one (4 or more), else whichever of a line and a parabola with
// the steady acceleration `accel` fits the samples better. Two or three
// frames near the top of a low hop are far from straight.
bool fit_incoming_path(const std::vector<double>& tau, const std::vector<cv::Point2d>& p,
                       const cv::Point2d& accel, Path* path);

// One followed point: its samples before and after the contact.
struct SplitSamples {
  std::vector<double> tb, ta;  // sample times (s) from a reference near the contact
  std::vector<cv::Point2d> pb, pa;
};

// Where the motion before the contact meets the motion after it.
struct Meeting {
  bool ok = false;
  double tau = 0;                // from the samples' reference time
  double miss_px = 0;            // how far apart the two fits pass there
  double residual_px = 0;        // RMS of the fits' residuals
  double speed_change_px_s = 0;  // |v_after − v_before| there
  Path before, after;            // the fitted motions
};

// Fits both sides with `model` and meets them; separate fits search
// [lo_s, hi_s] for the closest approach, the shared fit has one answer.
// `unit_s` (about a frame period) scales time in the shared fit.
Meeting meet(const SplitSamples& samples, FitModel model, double lo_s, double hi_s, double unit_s);

// Speeds along the velocity jump from v_before to v_after, the impulse's
// direction (out of the surface): how fast the body approached the surface
// before and left it after. False when the velocity does not change.
bool impulse_speeds(const cv::Point2d& v_before, const cv::Point2d& v_after, double* approach,
                    double* leave);

// RMS distance (px) of the samples from the paths fitted to each side.
double rms_residual(const SplitSamples& samples, const Path& before, const Path& after);

// argmin over [lo, hi] of dist(τ): a coarse scan, then golden-section refinement.
double minimise_on(const std::function<double(double)>& dist, double lo, double hi,
                   double* best_dist);

}  // namespace fbd::vision
