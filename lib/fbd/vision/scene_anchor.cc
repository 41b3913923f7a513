#include "fbd/vision/scene_anchor.h"

#include <algorithm>
#include <cmath>
#include <optional>
#include <utility>

#include <opencv2/imgproc.hpp>

#include "fbd/core/enum_names.h"
#include "fbd/core/error.h"
#include "fbd/core/math_constants.h"
#include "fbd/core/stats.h"

namespace fbd::vision {

constexpr EnumNames<MonocularOutput, 3> kMonocularOutputNames{
    {{MonocularOutput::kMetricDepth, "metric"},
     {MonocularOutput::kRelativeDepth, "relative"},
     {MonocularOutput::kInverseDepth, "inverse"}}};

std::string to_string(MonocularOutput output) {
  return enum_name(kMonocularOutputNames, output);
}

MonocularOutput parse_monocular_output(const std::string& name) {
  return parse_enum(kMonocularOutputNames, name, "monocular output", "output");
}

constexpr EnumNames<AnchorRegion, 2> kAnchorRegionNames{
    {{AnchorRegion::kObject, "object"}, {AnchorRegion::kBelow, "below"}}};

std::string to_string(AnchorRegion region) {
  return enum_name(kAnchorRegionNames, region);
}

AnchorRegion parse_anchor_region(const std::string& name) {
  return parse_enum(kAnchorRegionNames, name, "anchor region", "anchor_region");
}

cv::Mat anchor_region_pixels(const cv::Mat& object_mask, AnchorRegion region) {
  if (region == AnchorRegion::kObject) return object_mask;
  const cv::Rect b = cv::boundingRect(object_mask);
  const cv::Rect band = cv::Rect(b.x, b.y + b.height, b.width, std::max(2, b.height / 2)) &
                        cv::Rect(0, 0, object_mask.cols, object_mask.rows);
  if (b.area() == 0 || band.area() == 0) return object_mask;
  cv::Mat out(object_mask.size(), CV_8UC1, cv::Scalar(0));
  out(band).setTo(1);
  return out;
}

namespace {

bool positive_finite(double v) {
  return std::isfinite(v) && v > 0;
}

// The fit's depth at one network value; 0 where there is none.
double depth_at(const SceneAnchorFit& fit, double x) {
  if (!std::isfinite(x)) return 0;
  double depth = 0;
  if (fit.output == MonocularOutput::kInverseDepth) {
    const double inverse = fit.scale * x + fit.shift;
    if (inverse > 0) depth = 1 / inverse;
  } else if (x > 0) {
    depth = fit.scale * x;
  }
  // Kept only where it survives as a float.
  return depth > 0 && depth <= std::numeric_limits<float>::max() ? depth : 0;
}

// An anchor's residual is ℓ = ln(fitted depth / FBDepth's depth): the
// relative error to first order, but symmetric. A plain relative residual is
// bounded by −1 on one side, so a robust fit can "hide" a good anchor by
// sending its depth towards 0 (in depth) or infinity (in inverse depth) at
// little cost.
double cauchy_rho(double l, double c) {
  return 0.5 * c * c * std::log1p((l / c) * (l / c));
}
double cauchy_weight(double l, double c) {
  return 1 / (1 + (l / c) * (l / c));
}

struct Anchor {
  double x = 0, d = 0, w = 0;  // network value, FBDepth depth (m), trust
};

// The anchors tried as starting fits: all of them up to 48, else 48 spread
// over the list, so the exhaustive start stays cheap for many impacts.
std::vector<size_t> start_indices(size_t n) {
  constexpr size_t kMax = 48;
  std::vector<size_t> idx;
  for (size_t k = 0; k < std::min(n, kMax); ++k) idx.push_back(n <= kMax ? k : k * n / kMax);
  return idx;
}

// λ minimizing Σ w·ρ(λ − o): started from the best of the o themselves (so
// a majority of agreeing anchors wins whatever the others say), then
// reweighted means, which never increase the cost.
double robust_location(const std::vector<double>& o, const std::vector<double>& w, double c,
                       int iterations) {
  const auto cost = [&](double l) {
    double sum = 0;
    for (size_t i = 0; i < o.size(); ++i) sum += w[i] * cauchy_rho(l - o[i], c);
    return sum;
  };
  double l = o[0], best = cost(l);
  for (size_t j : start_indices(o.size()))
    if (const double cj = cost(o[j]); cj < best) best = cj, l = o[j];
  for (int it = 0; it < iterations; ++it) {
    double num = 0, den = 0;
    for (size_t i = 0; i < o.size(); ++i) {
      const double omega = w[i] * cauchy_weight(l - o[i], c);
      num += omega * o[i];
      den += omega;
    }
    const double next = num / den;
    const bool done = std::abs(next - l) < 1e-13;
    l = next;
    if (done) break;
  }
  return l;
}

// 1/depth = s·x + t, with ℓ_i = −ln(d_i·(s·x_i + t)); nullopt where some
// anchor would get no positive depth or the scale is not positive.
struct Line {
  double s = 0, t = 0;
};

std::optional<double> line_cost(const Line& line, const std::vector<Anchor>& anchors, double c) {
  if (!(line.s > 0)) return std::nullopt;
  double sum = 0;
  for (const Anchor& a : anchors) {
    const double v = a.d * (line.s * a.x + line.t);
    if (!(v > 0)) return std::nullopt;
    sum += a.w * cauchy_rho(std::log(v), c);
  }
  return std::isfinite(sum) ? std::optional<double>(sum) : std::nullopt;
}

// The best exact line through two anchors, then Gauss–Newton steps on the
// reweighted residuals, halved until the cost does not rise.
std::optional<Line> robust_line(const std::vector<Anchor>& anchors, double c, int iterations) {
  std::optional<Line> best;
  double best_cost = 0;
  const std::vector<size_t> idx = start_indices(anchors.size());
  for (size_t p = 0; p < idx.size(); ++p)
    for (size_t q = p + 1; q < idx.size(); ++q) {
      const Anchor &i = anchors[idx[p]], &j = anchors[idx[q]];
      if (!(std::abs(i.x - j.x) > 1e-6 * std::max(i.x, j.x))) continue;
      Line line;
      line.s = (1 / i.d - 1 / j.d) / (i.x - j.x);
      line.t = 1 / i.d - line.s * i.x;
      const auto cost = line_cost(line, anchors, c);
      if (cost && (!best || *cost < best_cost)) best = line, best_cost = *cost;
    }
  if (!best) return std::nullopt;

  Line line = *best;
  for (int it = 0; it < iterations; ++it) {
    double h00 = 0, h01 = 0, h11 = 0, g0 = 0, g1 = 0;
    for (const Anchor& a : anchors) {
      const double inverse = line.s * a.x + line.t;
      const double l = std::log(a.d * inverse);
      const double j0 = a.x / inverse, j1 = 1 / inverse;  // ∂ℓ/∂s, ∂ℓ/∂t
      const double omega = a.w * cauchy_weight(l, c);
      h00 += omega * j0 * j0;
      h01 += omega * j0 * j1;
      h11 += omega * j1 * j1;
      g0 += omega * j0 * l;
      g1 += omega * j1 * l;
    }
    const double det = h00 * h11 - h01 * h01;
    if (!(det > 1e-12 * h00 * h11)) break;  // weight left on anchors of one value
    const double ds = -(h11 * g0 - h01 * g1) / det, dt = -(h00 * g1 - h01 * g0) / det;
    bool stepped = false;
    for (double step = 1; step > 1e-9; step /= 2) {
      const Line next{line.s + step * ds, line.t + step * dt};
      const auto cost = line_cost(next, anchors, c);
      if (cost && *cost <= best_cost) {
        line = next;
        best_cost = *cost;
        stepped = true;
        break;
      }
    }
    // Converged when the step no longer moves any anchor's inverse depth.
    double moved = 0;
    for (const Anchor& a : anchors)
      moved = std::max(moved, std::abs(ds * a.x + dt) / (line.s * a.x + line.t));
    if (!stepped || moved < 1e-12) break;
  }
  return line;
}

SceneAnchorFit failed(SceneAnchorFit fit, std::string reason) {
  fit.scale = kNaN;
  fit.shift = 0;
  fit.outliers = 0;
  std::fill(fit.weights.begin(), fit.weights.end(), 0.0);
  std::fill(fit.rel_residuals.begin(), fit.rel_residuals.end(), kNaN);
  fit.median_rel_residual = kNaN;
  fit.reason = std::move(reason);
  return fit;
}

}  // namespace

SceneAnchorFit fit_scene_anchor(MonocularOutput output, const std::vector<SceneAnchor>& anchors,
                                const SceneAnchorOptions& options) {
  if (!(options.residual_scale > 0))
    throw_input_error("scene anchor", "residual scale must be positive", "residual_scale");
  if (options.max_iterations < 1)
    throw_input_error("scene anchor", "needs at least one iteration", "max_iterations");

  SceneAnchorFit fit;
  fit.output = output;
  fit.weights.assign(anchors.size(), 0.0);
  fit.rel_residuals.assign(anchors.size(), kNaN);
  if (anchors.empty()) return failed(fit, "no anchors (no impact with a depth)");

  std::vector<size_t> used_index;
  std::vector<Anchor> used;
  double x_min = 0, x_max = 0;
  for (size_t i = 0; i < anchors.size(); ++i) {
    const SceneAnchor& a = anchors[i];
    if (!positive_finite(a.network_value) || !positive_finite(a.depth_m) ||
        !positive_finite(a.weight))
      continue;
    if (used.empty()) x_min = x_max = a.network_value;
    x_min = std::min(x_min, a.network_value);
    x_max = std::max(x_max, a.network_value);
    used_index.push_back(i);
    used.push_back({a.network_value, a.depth_m, a.weight});
  }
  fit.anchors_used = used.size();
  if (used.empty())
    return failed(fit, "no anchor with a positive finite network value, depth and weight (" +
                           std::to_string(anchors.size()) + " given)");

  const double c = options.residual_scale;
  const bool inverse = output == MonocularOutput::kInverseDepth;
  // A shift needs two anchors the network tells apart.
  if (inverse && x_max - x_min > 1e-6 * x_max) {
    const std::optional<Line> line = robust_line(used, c, options.max_iterations);
    if (!line)
      return failed(fit,
                    "no inverse-depth line through two anchors has a positive scale and a "
                    "positive depth at every anchor: the impacts' depths do not fall as the "
                    "network's inverse depth rises");
    fit.scale = line->s;
    fit.shift = line->t;
  } else {
    // One parameter: ln s is a robust location of the anchors' log offsets,
    // ln(d / x) for depth outputs and −ln(d·x) for inverse depth (t = 0).
    std::vector<double> o, w;
    for (const Anchor& a : used) {
      o.push_back(inverse ? -std::log(a.d * a.x) : std::log(a.d / a.x));
      w.push_back(a.w);
    }
    fit.scale = std::exp(robust_location(o, w, c, options.max_iterations));
    fit.shift = 0;
  }
  if (!positive_finite(fit.scale))
    return failed(fit, "the fitted scale is not positive and finite");

  std::vector<double> abs_rel;
  for (size_t k = 0; k < used.size(); ++k) {
    const size_t i = used_index[k];
    const double depth = depth_at(fit, used[k].x);
    if (!(depth > 0))
      return failed(fit, "the fit gives no positive depth at anchor " + std::to_string(i) +
                             " (network value " + std::to_string(used[k].x) + ")");
    fit.weights[i] = cauchy_weight(std::log(depth / used[k].d), c);
    fit.outliers += fit.weights[i] < 0.1;
    fit.rel_residuals[i] = (depth - used[k].d) / used[k].d;
    abs_rel.push_back(std::abs(fit.rel_residuals[i]));
  }
  fit.median_rel_residual = median(std::move(abs_rel));
  return fit;
}

cv::Mat apply_scene_anchor(const SceneAnchorFit& fit, const cv::Mat& network) {
  if (!fit.ok()) throw_input_error("scene anchor", "no fit to apply: " + fit.reason);
  if (network.empty() || network.type() != CV_32FC1)
    throw_input_error("scene anchor",
                      "network map is " +
                          (network.empty() ? std::string("empty")
                                           : std::string(cv::typeToString(network.type()))) +
                          ", not CV_32FC1",
                      "network");
  cv::Mat depth(network.size(), CV_32FC1);
  for (int r = 0; r < network.rows; ++r) {
    const float* x = network.ptr<float>(r);
    float* d = depth.ptr<float>(r);
    for (int c = 0; c < network.cols; ++c) d[c] = static_cast<float>(depth_at(fit, x[c]));
  }
  return depth;
}

}  // namespace fbd::vision
