#pragma once
// The centre of an anchor from the part of it the LiDAR sees. The sensor sees
// only the front of the anchor, so the centroid of its points sits up to half
// a width in front of the true centre. We assume a body whose horizontal
// cross-sections are round or square (a box at any yaw, a cone, a cylinder,
// a person): each is as deep as it is wide, so its centre lies half its width
// behind its front-most point. Details in docs/lidar-anchor.md.
#include <array>
#include <cstddef>
#include <vector>

namespace fbd::lidar {

using Point3 = std::array<double, 3>;

struct AnchorCentre {
  Point3 center_m{};       // same frame as the input points
  Point3 foot_m{};         // center_m dropped onto the ground plane
  double height_m = 0;     // of the centre above the ground
  size_t body_points = 0;  // points kept after dropping tripod legs
};

// `points_m`: the anchor cluster; `ground_plane`: a x + b y + c z + d = 0 with
// a unit normal pointing up; `sensor_m`: the LiDAR origin in the same frame;
// `range_noise_m`: 1 sigma sensor range noise; `ground_clearance_m`: how far
// above the plane points were removed as ground (a body whose lowest point is
// within twice that stands on the floor). Needs at least one point.
AnchorCentre estimate_anchor_centre(const std::vector<Point3>& points_m,
                                    const std::array<double, 4>& ground_plane,
                                    const Point3& sensor_m, double range_noise_m,
                                    double ground_clearance_m);

}  // namespace fbd::lidar
