#pragma once
// The anchor range: the ground-truth distance of a clip, measured the way the
// study did it. A static anchor stands at the collision spot; a few seconds of
// the Livox non-repetitive scan are merged into one dense cloud; we find the
// ground, cut the rest into clusters, pick the anchor and measure from the
// camera centre. The method and every option are described in
// docs/lidar-anchor.md.
#include <array>
#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>

#include "fbd/io/point_cloud.h"
#include "fbd/io/rig.h"

namespace fbd::lidar {

enum class AnchorSelection {
  kNearestToOpticalAxis,  // the camera was aimed at the collision spot
  kHint,                  // manifest anchor_azimuth_deg / anchor_elevation_deg
  kHighestReflectivity,   // a retro-reflective or white anchor among dull clutter
};

const char* to_string(AnchorSelection selection);

struct AnchorRangeOptions {
  // Region of interest, measured from the camera centre.
  double min_range_m = 0.5;    // closer returns are the operator, the tripod of the rig
  double max_range_m = 120.0;  // beyond it a 0.3 m anchor gets only a handful of returns
  // Candidates must lie within this angle of the camera's optical axis (the
  // anchor is in the picture); 0 disables the crop.
  double fov_half_angle_deg = 45.0;

  // Hint: where the anchor is as seen from the LiDAR (Livox frame: azimuth
  // from x towards y, elevation from the x-y plane), and how far off the
  // anchor cluster may be.
  std::optional<double> hint_azimuth_deg;
  std::optional<double> hint_elevation_deg;
  double hint_tolerance_deg = 5.0;

  // Sensor: 1 sigma range noise (Livox Mid-70: 2 cm).
  double range_noise_m = 0.02;
  // Work resolution for the ground fit and the clustering; the range itself
  // comes from the full-resolution points of the chosen cluster.
  double voxel_size_m = 0.05;

  // Ground plane by RANSAC.
  double ground_distance_threshold_m = 0.06;  // 3 sigma of the range noise
  int ground_max_iterations = 500;
  double ground_max_tilt_deg = 40.0;  // from the camera's up axis: its pitch plus a slope

  // Euclidean clustering of what stands above the ground.
  double cluster_tolerance_m = 0.25;
  size_t min_cluster_points = 5;        // at full resolution
  size_t max_cluster_points = 2000000;  // at full resolution
  double max_anchor_extent_m = 2.5;     // larger clusters are walls, cars, trees
  double min_anchor_height_m = 0.15;    // top above the ground; lower ones are ground noise

  AnchorSelection selection = AnchorSelection::kNearestToOpticalAxis;
  // Ambiguous when the runner-up scores at least this fraction of the winner.
  double ambiguity_ratio = 0.8;
};

struct AnchorRange {
  // Camera centre to the anchor's centre.
  double range_m = 0;
  // Camera centre to the anchor's foot point: its centre dropped onto the
  // fitted ground along the plane normal. The anchor stands at the collision
  // spot, so this is the collision distance downstream uses.
  double ground_range_m = 0;
  // Robust spread (1.4826 MAD) of the cluster's per-point ranges from the
  // camera centre: the anchor's visible depth plus sensor noise.
  double spread_m = 0;
  std::array<double, 3> centroid_camera_m{};  // mean of the cluster's points, camera frame
  std::array<double, 3> center_camera_m{};    // estimated anchor centre, camera frame
  std::array<double, 3> foot_camera_m{};      // foot point on the ground, camera frame
  size_t point_count = 0;                     // full-resolution points of the anchor cluster
  size_t cluster_count = 0;                   // candidate clusters that passed the size checks
  bool ambiguous = false;
  std::string ambiguity_reason;
  // Ground plane in the camera frame: a x + b y + c z + d = 0, (a, b, c) a
  // unit normal pointing up (towards the camera side).
  std::array<double, 4> ground_plane{};
  AnchorSelection selection = AnchorSelection::kNearestToOpticalAxis;
};

// Points are in the LiDAR frame; the rig's lidar→camera transform takes them to
// the camera. Throws fbd::Error (input) when the options are inconsistent, no
// ground plane is found, or no anchor cluster is found ("no anchor cluster ...").
// Does not log: check `ambiguous`.
AnchorRange estimate_anchor_range(const io::PointCloud& cloud, const io::Rig& rig,
                                  const AnchorRangeOptions& options = {});

// Reads any supported point-cloud file (LVX, PCD, PLY, CSV), estimates the
// range, and logs a warning naming the file when the pick is ambiguous.
// Errors name the file.
AnchorRange estimate_anchor_range_file(const std::filesystem::path& path, const io::Rig& rig,
                                       const AnchorRangeOptions& options = {});

// Signed disagreement ground_range_m − measured_distance_m, logged as a
// warning naming `subject` when it exceeds tolerance_m.
double report_distance_disagreement(const AnchorRange& range, double measured_distance_m,
                                    const std::string& subject, double tolerance_m = 0.1);

}  // namespace fbd::lidar
