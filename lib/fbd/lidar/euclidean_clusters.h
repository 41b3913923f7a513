#pragma once
// Euclidean clustering: the connected components of the graph that links
// every two points at most `tolerance_m` apart (what PCL's
// EuclideanClusterExtraction returns), computed on a grid of cells whose
// diagonal is the tolerance, so the points of one cell join without a
// search and two cells join on the first close pair found.
#include <Eigen/Core>
#include <vector>

namespace fbd::lidar {

// Clusters as indices into `points`, largest first (ties: lowest first index
// first); every point is in exactly one cluster. Throws fbd::Error (input)
// for a tolerance <= 0.
std::vector<std::vector<int>> euclidean_clusters(const std::vector<Eigen::Vector3d>& points,
                                                 double tolerance_m);

}  // namespace fbd::lidar
