#include "fbd/vision/motion_fit.h"

#include <algorithm>
#include <cmath>

#include "fbd/core/enum_names.h"
#include "fbd/core/error.h"

namespace fbd::vision {

namespace {

// Least-squares polynomial of `degree` through (tau, v); false when singular.
bool fit_poly(const std::vector<double>& tau, const std::vector<double>& v, int degree,
              std::array<double, 3>* coef) {
  const int m = degree + 1;
  double ata[3][3] = {}, atb[3] = {};
  for (size_t i = 0; i < tau.size(); ++i) {
    double pw[3] = {1.0, tau[i], tau[i] * tau[i]};
    for (int r = 0; r < m; ++r) {
      atb[r] += pw[r] * v[i];
      for (int c = 0; c < m; ++c) ata[r][c] += pw[r] * pw[c];
    }
  }
  cv::Mat a(m, m, CV_64F), b(m, 1, CV_64F), x;
  for (int r = 0; r < m; ++r) {
    b.at<double>(r) = atb[r];
    for (int c = 0; c < m; ++c) a.at<double>(r, c) = ata[r][c];
  }
  if (!cv::solve(a, b, x, cv::DECOMP_CHOLESKY)) return false;
  *coef = {0, 0, 0};
  for (int r = 0; r < m; ++r) (*coef)[r] = x.at<double>(r);
  return true;
}

}  // namespace

bool fit_path(const std::vector<double>& tau, const std::vector<cv::Point2d>& p, int degree,
              Path* path) {
  std::vector<double> xs(p.size()), ys(p.size());
  for (size_t i = 0; i < p.size(); ++i) {
    xs[i] = p[i].x;
    ys[i] = p[i].y;
  }
  return fit_poly(tau, xs, degree, &path->x) && fit_poly(tau, ys, degree, &path->y);
}

bool fit_path_with_acceleration(const std::vector<double>& tau, const std::vector<cv::Point2d>& p,
                                const cv::Point2d& accel, Path* path) {
  std::vector<cv::Point2d> level(p.size());
  for (size_t i = 0; i < p.size(); ++i) level[i] = p[i] - 0.5 * tau[i] * tau[i] * accel;
  if (p.size() < 2 || !fit_path(tau, level, 1, path)) return false;
  path->x[2] = 0.5 * accel.x;
  path->y[2] = 0.5 * accel.y;
  return true;
}

bool fit_incoming_path(const std::vector<double>& tau, const std::vector<cv::Point2d>& p,
                       const cv::Point2d& accel, Path* path) {
  if (p.size() >= 4) return fit_path(tau, p, 2, path);
  Path line, curved;
  if (!fit_path(tau, p, 1, &line)) return false;
  *path = line;
  if (accel.dot(accel) > 0 && fit_path_with_acceleration(tau, p, accel, &curved)) {
    SplitSamples s;
    s.tb = tau, s.pb = p;
    if (rms_residual(s, curved, curved) < rms_residual(s, line, line)) *path = curved;
  }
  return true;
}

namespace {

// Least squares of one coordinate with a shared τ² term: before-samples
// a·τ² + b1·τ + c1, after-samples a·τ² + b2·τ + c2. τ is scaled by `unit` so
// the normal equations stay well conditioned. coef = {a, b1, c1, b2, c2} in
// unscaled time; false when singular.
bool fit_shared(const std::vector<double>& tb, const std::vector<double>& vb,
                const std::vector<double>& ta, const std::vector<double>& va, double unit,
                std::array<double, 5>* coef) {
  cv::Matx<double, 5, 5> ata = cv::Matx<double, 5, 5>::zeros();
  cv::Vec<double, 5> atb(0, 0, 0, 0, 0);
  auto add = [&](double tau, double v, bool after) {
    const double u = tau / unit;
    cv::Vec<double, 5> row(u * u, after ? 0 : u, after ? 0 : 1, after ? u : 0, after ? 1 : 0);
    ata += row * row.t();
    atb += v * row;
  };
  for (size_t i = 0; i < tb.size(); ++i) add(tb[i], vb[i], false);
  for (size_t i = 0; i < ta.size(); ++i) add(ta[i], va[i], true);
  cv::Vec<double, 5> x;
  if (!cv::solve(ata, atb, x, cv::DECOMP_CHOLESKY)) return false;
  *coef = {x[0] / (unit * unit), x[1] / unit, x[2], x[3] / unit, x[4]};
  return true;
}

// The shared model: the paths' difference Δb·τ + Δc is linear, so the time of
// closest approach is −(Δb·Δc)/|Δb|².
Meeting meet_shared(const SplitSamples& s, double unit) {
  Meeting m;
  std::vector<double> xb, yb, xa, ya;
  for (const auto& p : s.pb) xb.push_back(p.x), yb.push_back(p.y);
  for (const auto& p : s.pa) xa.push_back(p.x), ya.push_back(p.y);
  std::array<double, 5> cx, cy;
  if (s.tb.size() + s.ta.size() < 5 || s.tb.size() < 2 || s.ta.size() < 2 ||
      !fit_shared(s.tb, xb, s.ta, xa, unit, &cx) || !fit_shared(s.tb, yb, s.ta, ya, unit, &cy))
    return m;
  const cv::Point2d db(cx[1] - cx[3], cy[1] - cy[3]), dc(cx[2] - cx[4], cy[2] - cy[4]);
  const double dd = db.dot(db);
  if (dd <= 0) return m;
  m.tau = -db.dot(dc) / dd;
  m.miss_px = cv::norm(db * m.tau + dc);
  m.speed_change_px_s = std::sqrt(dd);
  m.before.x = {cx[2], cx[1], cx[0]}, m.before.y = {cy[2], cy[1], cy[0]};
  m.after.x = {cx[4], cx[3], cx[0]}, m.after.y = {cy[4], cy[3], cy[0]};
  m.residual_px = rms_residual(s, m.before, m.after);
  m.ok = true;
  return m;
}

// argmin over [lo, hi] of dist(τ): a coarse scan, then golden-section refinement.
template <typename Dist>
double minimise(Dist dist, double lo, double hi, double* best_dist) {
  constexpr int kScan = 32;
  double best_tau = lo, best = dist(lo);
  for (int i = 1; i <= kScan; ++i) {
    const double tau = lo + (hi - lo) * i / kScan;
    const double d = dist(tau);
    if (d < best) best = d, best_tau = tau;
  }
  const double step = (hi - lo) / kScan;
  double a = std::max(lo, best_tau - step), b = std::min(hi, best_tau + step);
  const double g = 0.5 * (std::sqrt(5.0) - 1.0);
  double c = b - g * (b - a), d = a + g * (b - a);
  double fc = dist(c), fd = dist(d);
  for (int it = 0; it < 40; ++it) {
    if (fc < fd) {
      b = d, d = c, fd = fc, c = b - g * (b - a), fc = dist(c);
    } else {
      a = c, c = d, fc = fd, d = a + g * (b - a), fd = dist(d);
    }
  }
  const double tau = 0.5 * (a + b);
  const double f = dist(tau);
  if (f < best) best = f, best_tau = tau;
  *best_dist = best;
  return best_tau;
}

// Separate fits of `degree` per side: the closest approach within [lo, hi].
Meeting meet_separate(const SplitSamples& s, int degree, double lo, double hi) {
  Meeting m;
  Path& before = m.before;
  Path& after = m.after;
  if (static_cast<int>(s.tb.size()) < degree + 1 || static_cast<int>(s.ta.size()) < degree + 1 ||
      !fit_path(s.tb, s.pb, degree, &before) || !fit_path(s.ta, s.pa, degree, &after))
    return m;
  m.tau =
      minimise([&](double t) { return cv::norm(before.at(t) - after.at(t)); }, lo, hi, &m.miss_px);
  m.speed_change_px_s = cv::norm(after.velocity(m.tau) - before.velocity(m.tau));
  m.residual_px = rms_residual(s, before, after);
  m.ok = true;
  return m;
}

}  // namespace

bool impulse_speeds(const cv::Point2d& v_before, const cv::Point2d& v_after, double* approach,
                    double* leave) {
  cv::Point2d out = v_after - v_before;
  const double jump = cv::norm(out);
  if (jump <= 0) return false;
  out *= 1.0 / jump;
  *approach = -v_before.dot(out);
  *leave = v_after.dot(out);
  return true;
}

double rms_residual(const SplitSamples& s, const Path& before, const Path& after) {
  double sum = 0;
  for (size_t i = 0; i < s.tb.size(); ++i)
    sum += std::pow(cv::norm(s.pb[i] - before.at(s.tb[i])), 2);
  for (size_t i = 0; i < s.ta.size(); ++i)
    sum += std::pow(cv::norm(s.pa[i] - after.at(s.ta[i])), 2);
  return std::sqrt(sum / std::max<size_t>(1, s.tb.size() + s.ta.size()));
}

double minimise_on(const std::function<double(double)>& dist, double lo, double hi,
                   double* best_dist) {
  return minimise(dist, lo, hi, best_dist);
}

Meeting meet(const SplitSamples& s, FitModel model, double lo_s, double hi_s, double unit_s) {
  if (model == FitModel::kShared || model == FitModel::kAuto) return meet_shared(s, unit_s);
  return meet_separate(s, model == FitModel::kLinear ? 1 : 2, lo_s, hi_s);
}

constexpr EnumNames<FitModel, 4> kFitModelNames{{{FitModel::kAuto, "auto"},
                                                 {FitModel::kLinear, "linear"},
                                                 {FitModel::kQuadratic, "quadratic"},
                                                 {FitModel::kShared, "shared"}}};

std::string to_string(FitModel model) {
  return enum_name(kFitModelNames, model);
}

FitModel parse_fit_model(const std::string& name) {
  return parse_enum(kFitModelNames, name, "fit model", "fit");
}

}  // namespace fbd::vision
