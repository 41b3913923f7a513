#include "fbd/lidar/anchor_range.h"

#include <pcl/ModelCoefficients.h>
#include <pcl/console/print.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/sample_consensus/method_types.h>
#include <pcl/sample_consensus/model_types.h>
#include <pcl/segmentation/sac_segmentation.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <sstream>
#include <unordered_map>

#include "fbd/core/error.h"
#include "fbd/core/log.h"
#include "fbd/core/math_constants.h"
#include "fbd/core/stats.h"
#include "fbd/lidar/anchor_centre.h"
#include "fbd/lidar/euclidean_clusters.h"

namespace fbd::lidar {
namespace {

using Eigen::Matrix3d;
using Eigen::Vector3d;
// Angular scores get this floor so two clusters a hair off the axis (or the
// hint) are not told apart by a ratio of tiny angles.
constexpr double kAngleFloorDeg = 1.0;
// A rival cluster makes the pick ambiguous only if it looks at least this big
// next to the winner (points × range², about its area facing the sensor).
constexpr double kRivalSizeFraction = 0.1;

struct Transform {
  Matrix3d r;
  Vector3d t;
};

Transform rig_transform(const io::Rig& rig) {
  Transform x;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) x.r(i, j) = rig.lidar_to_camera_rotation[i][j];
    x.t[i] = rig.lidar_to_camera_translation_m[i];
  }
  return x;
}

void check_options(const AnchorRangeOptions& o) {
  auto bad = [](const char* field, const char* reason) {
    throw_input_error("anchor range options", reason, field);
  };
  if (!(o.min_range_m >= 0) || !(o.max_range_m > o.min_range_m))
    bad("max_range_m", "need 0 <= min_range_m < max_range_m");
  if (!(o.fov_half_angle_deg >= 0 && o.fov_half_angle_deg <= 180))
    bad("fov_half_angle_deg", "must lie in [0, 180]");
  if (!(o.voxel_size_m > 0)) bad("voxel_size_m", "must be positive");
  if (!(o.ground_distance_threshold_m > 0)) bad("ground_distance_threshold_m", "must be positive");
  if (o.ground_max_iterations <= 0) bad("ground_max_iterations", "must be positive");
  if (!(o.ground_max_tilt_deg > 0 && o.ground_max_tilt_deg < 90))
    bad("ground_max_tilt_deg", "must lie in (0, 90)");
  if (!(o.cluster_tolerance_m > 0)) bad("cluster_tolerance_m", "must be positive");
  if (o.min_cluster_points == 0 || o.max_cluster_points < o.min_cluster_points)
    bad("min_cluster_points", "need 0 < min_cluster_points <= max_cluster_points");
  if (!(o.max_anchor_extent_m > 0)) bad("max_anchor_extent_m", "must be positive");
  if (!(o.range_noise_m >= 0)) bad("range_noise_m", "must not be negative");
  if (!(o.ambiguity_ratio > 0 && o.ambiguity_ratio <= 1))
    bad("ambiguity_ratio", "must lie in (0, 1]");
  if (o.hint_azimuth_deg.has_value() != o.hint_elevation_deg.has_value())
    bad("hint_azimuth_deg", "give both azimuth and elevation, or neither");
  if (o.selection == AnchorSelection::kHint && !o.hint_azimuth_deg)
    bad("selection", "hint selection needs hint_azimuth_deg and hint_elevation_deg");
  if (!(o.hint_tolerance_deg > 0)) bad("hint_tolerance_deg", "must be positive");
}

// Full-resolution points in the camera frame, with the voxel each falls in.
struct WorkCloud {
  std::vector<Vector3d> p;
  std::vector<Vector3d> p_lidar;
  std::vector<uint8_t> reflectivity;
  std::vector<uint32_t> voxel;
  pcl::PointCloud<pcl::PointXYZ>::Ptr voxels{new pcl::PointCloud<pcl::PointXYZ>};
};

// A hash grid rather than pcl::VoxelGrid: it keeps the point→voxel map we need
// to go back to full resolution, and has no limit on the number of cells.
WorkCloud prepare(const io::PointCloud& cloud, const Transform& x, const AnchorRangeOptions& o) {
  WorkCloud w;
  w.p.reserve(cloud.points.size());
  std::unordered_map<uint64_t, uint32_t> index;
  std::vector<Vector3d> sums;
  std::vector<uint32_t> counts;
  const double inv = 1.0 / o.voxel_size_m;
  for (const io::LidarPoint& q : cloud.points) {
    const Vector3d pl(q.x_m, q.y_m, q.z_m);
    const Vector3d p = x.r * pl + x.t;
    const double r = p.norm();
    if (!(r >= o.min_range_m && r <= o.max_range_m)) continue;
    // 21 bits per axis: ±52 km at 5 cm cells, far beyond any LiDAR.
    auto cell = [&](double c) {
      return static_cast<uint64_t>(static_cast<int64_t>(std::floor(c * inv)) + (1 << 20)) &
             0x1FFFFF;
    };
    const uint64_t key = cell(p.x()) | (cell(p.y()) << 21) | (cell(p.z()) << 42);
    auto [it, inserted] = index.emplace(key, static_cast<uint32_t>(sums.size()));
    if (inserted) {
      sums.push_back(Vector3d::Zero());
      counts.push_back(0);
    }
    sums[it->second] += p;
    ++counts[it->second];
    w.p.push_back(p);
    w.p_lidar.push_back(pl);
    w.reflectivity.push_back(q.reflectivity);
    w.voxel.push_back(it->second);
  }
  w.voxels->resize(sums.size());
  for (size_t v = 0; v < sums.size(); ++v) {
    const Vector3d c = sums[v] / counts[v];
    (*w.voxels)[v] = pcl::PointXYZ(static_cast<float>(c.x()), static_cast<float>(c.y()),
                                   static_cast<float>(c.z()));
  }
  return w;
}

// RANSAC for a plane roughly perpendicular to the camera's up axis (−y), so
// walls and the anchor's faces cannot win. Returns a unit normal pointing up.
using Plane = std::array<double, 4>;  // unit normal (up) and offset: height = n·p + d

struct LevelPlanes {
  Plane ground;
  std::vector<Plane> ceilings;
};

// The most populated plane of `cloud` within the options' tilt of level,
// with its normal turned up; false when there is none.
bool level_plane(const pcl::PointCloud<pcl::PointXYZ>::Ptr& cloud, const AnchorRangeOptions& o,
                 Plane* plane, std::vector<bool>* on_plane) {
  if (cloud->size() < 3) return false;
  // "No model found" is an answer here (no ceiling outdoors), not a message.
  pcl::console::setVerbosityLevel(pcl::console::L_ALWAYS);
  pcl::SACSegmentation<pcl::PointXYZ> seg;
  seg.setOptimizeCoefficients(true);
  seg.setModelType(pcl::SACMODEL_PERPENDICULAR_PLANE);
  seg.setMethodType(pcl::SAC_RANSAC);
  seg.setAxis(Eigen::Vector3f(0.0f, -1.0f, 0.0f));
  seg.setEpsAngle(o.ground_max_tilt_deg * kRadPerDeg);
  seg.setDistanceThreshold(o.ground_distance_threshold_m);
  seg.setMaxIterations(o.ground_max_iterations);
  seg.setInputCloud(cloud);
  pcl::PointIndices inliers;
  pcl::ModelCoefficients coefficients;
  seg.segment(inliers, coefficients);
  if (inliers.indices.size() < 3 || coefficients.values.size() != 4) return false;
  Vector3d n(coefficients.values[0], coefficients.values[1], coefficients.values[2]);
  double d = coefficients.values[3];
  const double len = n.norm();
  n /= len;
  d /= len;
  if (n.y() > 0) {  // camera y points down: an upward normal has negative y
    n = -n;
    d = -d;
  }
  *plane = {n.x(), n.y(), n.z(), d};
  on_plane->assign(cloud->size(), false);
  for (int i : inliers.indices) (*on_plane)[static_cast<size_t>(i)] = true;
  return true;
}

pcl::PointCloud<pcl::PointXYZ>::Ptr points_where(const pcl::PointCloud<pcl::PointXYZ>& cloud,
                                                 const std::function<bool(size_t)>& keep) {
  pcl::PointCloud<pcl::PointXYZ>::Ptr out(new pcl::PointCloud<pcl::PointXYZ>);
  for (size_t i = 0; i < cloud.size(); ++i)
    if (keep(i)) out->push_back(cloud[i]);
  return out;
}

// The ground: the most populated level plane below the camera. A level plane
// above the camera is a ceiling: indoors it can hold more returns than the
// floor (it is nearer), and far down a hall its returns thin out into
// fragments that would pass for anchors. Both are found and set aside.
LevelPlanes fit_level_planes(const WorkCloud& w, const AnchorRangeOptions& o) {
  if (w.voxels->size() < 3)
    throw_input_error("", "too few points in the range of interest for a ground plane");
  LevelPlanes out;
  pcl::PointCloud<pcl::PointXYZ>::Ptr cloud = w.voxels;
  Plane plane;
  std::vector<bool> on_plane;
  constexpr int kMaxPlanesAbove = 2;
  bool found = false;
  for (int attempt = 0; attempt <= kMaxPlanesAbove && !found; ++attempt) {
    if (!level_plane(cloud, o, &plane, &on_plane)) break;
    if (plane[3] > 0) {  // the camera stands plane[3] above it
      out.ground = plane;
      found = true;
    } else {
      out.ceilings.push_back(plane);
      cloud = points_where(*cloud, [&](size_t i) { return !on_plane[i]; });
    }
  }
  if (!found)
    throw_input_error("", "no ground plane found (nothing level within " +
                              std::to_string(o.ground_max_tilt_deg) +
                              " degrees of the camera's down axis, below the camera)");
  if (out.ceilings.empty()) {
    // A level surface of at least this many voxels above the camera's own
    // level (half a square metre at 5 cm) is no anchor.
    constexpr size_t kMinCeilingVoxels = 200;
    const Vector3d up(out.ground[0], out.ground[1], out.ground[2]);
    const pcl::PointCloud<pcl::PointXYZ>::Ptr above = points_where(*w.voxels, [&](size_t i) {
      return up.dot((*w.voxels)[i].getVector3fMap().cast<double>()) > 0;
    });
    if (above->size() >= kMinCeilingVoxels && level_plane(above, o, &plane, &on_plane) &&
        static_cast<size_t>(std::count(on_plane.begin(), on_plane.end(), true)) >=
            kMinCeilingVoxels &&
        plane[3] < 0)
      out.ceilings.push_back(plane);
  }
  return out;
}

struct Candidate {
  std::vector<size_t> points;  // into WorkCloud
  Vector3d centroid = Vector3d::Zero();
  double off_axis_deg = 0;
  double hint_deg = std::numeric_limits<double>::infinity();  // nearest point to the hint
  double reflectivity = 0;                                    // median
  double score = 0;                                           // larger is better
};

double angle_deg(const Vector3d& a, const Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b)) / kRadPerDeg;
}

std::string describe(const Candidate& c, AnchorSelection s) {
  std::ostringstream out;
  out.precision(3);
  out << c.points.size() << " points at " << c.centroid.norm() << " m, ";
  switch (s) {
    case AnchorSelection::kNearestToOpticalAxis:
      out << c.off_axis_deg << " deg off the optical axis";
      break;
    case AnchorSelection::kHint:
      out << "its nearest point " << c.hint_deg << " deg from the hint";
      break;
    case AnchorSelection::kHighestReflectivity:
      out << "reflectivity " << c.reflectivity;
      break;
  }
  return out.str();
}

}  // namespace

const char* to_string(AnchorSelection selection) {
  switch (selection) {
    case AnchorSelection::kNearestToOpticalAxis:
      return "nearest_to_optical_axis";
    case AnchorSelection::kHint:
      return "hint";
    case AnchorSelection::kHighestReflectivity:
      return "highest_reflectivity";
  }
  return "unknown";
}

AnchorRange estimate_anchor_range(const io::PointCloud& cloud, const io::Rig& rig,
                                  const AnchorRangeOptions& o) {
  check_options(o);
  const Transform x = rig_transform(rig);
  const WorkCloud w = prepare(cloud, x, o);
  const LevelPlanes planes = fit_level_planes(w, o);
  const Plane& plane = planes.ground;
  const Vector3d n(plane[0], plane[1], plane[2]);
  auto height = [&](const Vector3d& p) { return n.dot(p) + plane[3]; };
  // On or above a ceiling: its far returns thin out into fragments that
  // would pass for anchors.
  auto on_a_ceiling = [&](const Vector3d& p) {
    for (const Plane& c : planes.ceilings)
      if (Vector3d(c[0], c[1], c[2]).dot(p) + c[3] >= -o.ground_distance_threshold_m) return true;
    return false;
  };

  // Cluster the voxels that stand above the ground inside the field of view.
  const double cos_fov = std::cos(o.fov_half_angle_deg * kRadPerDeg);
  pcl::PointCloud<pcl::PointXYZ>::Ptr above(new pcl::PointCloud<pcl::PointXYZ>);
  std::vector<int> above_of_voxel(w.voxels->size(), -1);
  for (size_t v = 0; v < w.voxels->size(); ++v) {
    const Vector3d c = (*w.voxels)[v].getVector3fMap().cast<double>();
    if (height(c) <= o.ground_distance_threshold_m || on_a_ceiling(c)) continue;
    if (o.fov_half_angle_deg > 0 && c.z() < cos_fov * c.norm()) continue;
    above_of_voxel[v] = static_cast<int>(above->size());
    above->push_back((*w.voxels)[v]);
  }
  std::vector<Vector3d> above_xyz;
  above_xyz.reserve(above->size());
  for (const auto& q : *above) above_xyz.push_back(q.getVector3fMap().cast<double>());
  const std::vector<std::vector<int>> clusters =
      above_xyz.empty() ? std::vector<std::vector<int>>{}
                        : euclidean_clusters(above_xyz, o.cluster_tolerance_m);
  std::vector<int> cluster_of_above(above->size(), -1);
  for (size_t k = 0; k < clusters.size(); ++k) {
    for (int i : clusters[k]) cluster_of_above[static_cast<size_t>(i)] = static_cast<int>(k);
  }

  // Back to full resolution: each point joins its voxel's cluster if it is above the ground itself.
  std::vector<Candidate> all(clusters.size());
  for (size_t i = 0; i < w.p.size(); ++i) {
    const int a = above_of_voxel[w.voxel[i]];
    if (a < 0 || cluster_of_above[a] < 0) continue;
    if (height(w.p[i]) <= o.ground_distance_threshold_m) continue;
    all[cluster_of_above[a]].points.push_back(i);
  }

  std::optional<Vector3d> hint;
  if (o.hint_azimuth_deg) {
    const double az = *o.hint_azimuth_deg * kRadPerDeg, el = *o.hint_elevation_deg * kRadPerDeg;
    hint = Vector3d(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
  }

  std::vector<Candidate> candidates;
  size_t too_small = 0, too_large = 0, too_low = 0;
  for (Candidate& c : all) {
    const size_t count = c.points.size();
    if (count < o.min_cluster_points) {
      ++too_small;
      continue;
    }
    if (count > o.max_cluster_points) {
      ++too_large;
      continue;
    }
    Vector3d lo = Vector3d::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
    double top = -std::numeric_limits<double>::infinity();
    std::vector<double> refl;
    refl.reserve(count);
    for (size_t i : c.points) {
      c.centroid += w.p[i];
      lo = lo.cwiseMin(w.p[i]);
      hi = hi.cwiseMax(w.p[i]);
      top = std::max(top, height(w.p[i]));
      refl.push_back(w.reflectivity[i]);
    }
    if ((hi - lo).norm() > o.max_anchor_extent_m) {
      ++too_large;
      continue;
    }
    if (top < o.min_anchor_height_m) {
      ++too_low;
      continue;
    }
    c.centroid /= static_cast<double>(count);
    c.off_axis_deg = angle_deg(c.centroid, Vector3d::UnitZ());
    if (hint)
      for (size_t i : c.points) c.hint_deg = std::min(c.hint_deg, angle_deg(w.p_lidar[i], *hint));
    c.reflectivity = median(refl);
    candidates.push_back(std::move(c));
  }

  const size_t size_checked = candidates.size();
  if (o.selection == AnchorSelection::kHint) {
    candidates.erase(
        std::remove_if(candidates.begin(), candidates.end(),
                       [&](const Candidate& c) { return c.hint_deg > o.hint_tolerance_deg; }),
        candidates.end());
  }
  if (candidates.empty()) {
    std::ostringstream why;
    why << "no anchor cluster: " << clusters.size() << " clusters above the ground";
    if (!clusters.empty()) {
      why << " (" << too_small << " under " << o.min_cluster_points << " points, " << too_large
          << " larger than an anchor, " << too_low << " lower than " << o.min_anchor_height_m
          << " m";
      if (o.selection == AnchorSelection::kHint)
        why << ", " << size_checked << " not within " << o.hint_tolerance_deg << " deg of the hint";
      why << ")";
    }
    throw_input_error("", why.str());
  }

  for (Candidate& c : candidates) {
    switch (o.selection) {
      case AnchorSelection::kNearestToOpticalAxis:
        c.score = 1.0 / (c.off_axis_deg + kAngleFloorDeg);
        break;
      case AnchorSelection::kHint:
        // The cluster the marked direction falls on (or nearest): its
        // nearest point, not its centroid, which a tripod's legs pull down
        // by more than a distant fragment behind the anchor lies off.
        c.score = 1.0 / (c.hint_deg + kAngleFloorDeg);
        break;
      case AnchorSelection::kHighestReflectivity:
        c.score = c.reflectivity + 1.0;
        break;
    }
  }
  std::stable_sort(candidates.begin(), candidates.end(),
                   [](const Candidate& a, const Candidate& b) { return a.score > b.score; });
  const Candidate& best = candidates.front();

  AnchorRange out;
  out.selection = o.selection;
  out.cluster_count = size_checked;
  out.ground_plane = plane;
  out.point_count = best.points.size();
  // The runner-up: the best-scoring rival big enough to be an anchor too
  // (apparent size, points × range², against the winner's), so a stray piece
  // of a tripod leg does not make every pick ambiguous.
  auto apparent_size = [](const Candidate& c) {
    return c.points.size() * c.centroid.squaredNorm();
  };
  for (size_t k = 1; k < candidates.size(); ++k) {
    if (apparent_size(candidates[k]) < kRivalSizeFraction * apparent_size(best)) continue;
    if (candidates[k].score >= o.ambiguity_ratio * best.score) {
      out.ambiguous = true;
      out.ambiguity_reason = "two clusters are about equally plausible by " +
                             std::string(to_string(o.selection)) + ": chose " +
                             describe(best, o.selection) + " over " +
                             describe(candidates[k], o.selection);
    }
    break;
  }

  std::vector<Point3> pts;
  std::vector<double> ranges;
  pts.reserve(best.points.size());
  ranges.reserve(best.points.size());
  for (size_t i : best.points) {
    pts.push_back({w.p[i].x(), w.p[i].y(), w.p[i].z()});
    ranges.push_back(w.p[i].norm());
  }
  const AnchorCentre centre = estimate_anchor_centre(
      pts, plane, {x.t.x(), x.t.y(), x.t.z()}, o.range_noise_m, o.ground_distance_threshold_m);
  out.center_camera_m = centre.center_m;
  out.foot_camera_m = centre.foot_m;
  out.centroid_camera_m = {best.centroid.x(), best.centroid.y(), best.centroid.z()};
  auto norm = [](const Point3& p) { return std::sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]); };
  out.range_m = norm(centre.center_m);
  out.ground_range_m = norm(centre.foot_m);
  out.spread_m = ranges.size() > 1 ? robust_sigma(ranges) : 0.0;
  return out;
}

AnchorRange estimate_anchor_range_file(const std::filesystem::path& path, const io::Rig& rig,
                                       const AnchorRangeOptions& options) {
  const io::PointCloud cloud = io::read_point_cloud(path);
  AnchorRange range;
  try {
    range = estimate_anchor_range(cloud, rig, options);
  } catch (const Error& e) {
    throw Error(e.kind(), path.string(), e.reason(), e.field());
  }
  if (range.ambiguous) log::warn(path.string(), ": ambiguous anchor: ", range.ambiguity_reason);
  return range;
}

double report_distance_disagreement(const AnchorRange& range, double measured_distance_m,
                                    const std::string& subject, double tolerance_m) {
  const double diff = range.ground_range_m - measured_distance_m;
  if (std::abs(diff) > tolerance_m) {
    log::warn(subject, ": LiDAR anchor range ", range.ground_range_m, " m and measured distance_m ",
              measured_distance_m, " m disagree by ", diff, " m");
  }
  return diff;
}

}  // namespace fbd::lidar
