#pragma once
// Metric depth of the whole scene anchored on the impacts: a monocular
// network's map is right only up to a scale (and, for inverse depth, a shift),
// while each impact gives one metric depth, at the colliding object, from the
// sound's delay. A robust fit over the impacts turns the network's map into
// metric depth without LiDAR.
#include <opencv2/core.hpp>

#include <cstddef>
#include <limits>
#include <string>
#include <vector>

namespace fbd::vision {

// What a monocular network's map holds:
// - metric: depth in m (the fit still corrects its scale);
// - relative: depth right up to a scale;
// - inverse: inverse depth / disparity, right up to a scale and a shift.
enum class MonocularOutput { kMetricDepth, kRelativeDepth, kInverseDepth };
std::string to_string(MonocularOutput output);
MonocularOutput parse_monocular_output(const std::string& name);  // metric, relative, inverse

// Where the network is read at an impact: inside the object, or on the band
// of surface just below it, what a falling body lands on at the contact
// frame, at the body's depth (a network sees a surface better than a body a
// few pixels across).
enum class AnchorRegion { kObject, kBelow };
std::string to_string(AnchorRegion region);
AnchorRegion parse_anchor_region(const std::string& name);  // object, below

// The pixels (CV_8UC1, nonzero) to read at an impact whose body covers
// `object_mask` (CV_8UC1): the mask itself, or a band as wide as the body's
// box and half its height (at least 2 px) under it. The mask where the band
// leaves the frame.
cv::Mat anchor_region_pixels(const cv::Mat& object_mask, AnchorRegion region);

// One impact: what the network says at the object and what FBDepth says.
struct SceneAnchor {
  double network_value = 0;  // the network's output at the object (e.g. median_in_mask over the
                             // object's mask), in the network's own space
  double depth_m = 0;        // FBDepth's metric depth of the impact
  double weight = 1;         // trust in this impact; 0 leaves it out
};

struct SceneAnchorOptions {
  // Residual, as ln(fitted depth / FBDepth's depth) (≈ the relative error), at
  // which an anchor's robust weight halves: about a good impact's error. An
  // anchor more than 3 scales off (about 35 %) keeps under a tenth of its
  // weight and counts as an outlier.
  double residual_scale = 0.1;
  int max_iterations = 50;
};

// depth = scale · x for metric and relative outputs; 1 / depth = scale · x +
// shift for inverse outputs (shift 0 with fewer than two distinct anchor
// values).
struct SceneAnchorFit {
  MonocularOutput output = MonocularOutput::kRelativeDepth;
  double scale = std::numeric_limits<double>::quiet_NaN();
  double shift = 0;                   // in 1/m, inverse outputs only
  size_t anchors_used = 0;            // with a positive finite value, depth and weight
  size_t outliers = 0;                // used anchors left with under a tenth of their weight
  std::vector<double> weights;        // final robust weight per anchor, in [0, 1] (0 = not used)
  std::vector<double> rel_residuals;  // (fitted − FBDepth) / FBDepth depth per anchor (NaN = not
                                      // used or no fitted depth)
  double median_rel_residual = std::numeric_limits<double>::quiet_NaN();  // of |rel_residuals|
  std::string reason;  // why there is no fit; empty when there is one
  bool ok() const { return reason.empty(); }
};

// Robust least squares over the impacts: a Cauchy weight on each anchor's
// log depth ratio, so one wrong impact among several ends with almost no
// pull. The start is the best exact fit to one anchor (scale) or two
// (scale and shift) under that cost, then reweighted steps (starts are
// drawn from at most 48 anchors, so many impacts stay cheap).
// Anchors with a non-positive or non-finite value, depth or weight are left
// out. A fit that cannot be made returns with a `reason`: no usable anchor,
// no inverse-depth line with a positive scale and a positive depth at every
// anchor.
SceneAnchorFit fit_scene_anchor(MonocularOutput output, const std::vector<SceneAnchor>& anchors,
                                const SceneAnchorOptions& options = {});

// The network's CV_32FC1 map as metric depth (CV_32FC1, m). Pixels with no
// depth, where the network's value is not finite, a depth output is not
// positive, or the fitted inverse depth is not positive, are 0. Throws
// fbd::Error for a fit with a reason or a map of another type.
cv::Mat apply_scene_anchor(const SceneAnchorFit& fit, const cv::Mat& network);

}  // namespace fbd::vision
