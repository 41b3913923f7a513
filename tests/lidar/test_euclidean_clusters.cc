// The grid clustering against the definition: connected components of the
// graph linking points at most the tolerance apart, found by brute force.
#include <gtest/gtest.h>

#include <algorithm>
#include <numeric>
#include <random>

#include "fbd/core/error.h"
#include "fbd/lidar/euclidean_clusters.h"

namespace fbd::lidar {
namespace {

std::vector<std::vector<int>> brute_force(const std::vector<Eigen::Vector3d>& p, double tol) {
  std::vector<int> parent(p.size());
  std::iota(parent.begin(), parent.end(), 0);
  auto find = [&](int a) {
    while (parent[a] != a) a = parent[a];
    return a;
  };
  for (size_t i = 0; i < p.size(); ++i)
    for (size_t j = i + 1; j < p.size(); ++j)
      if ((p[i] - p[j]).norm() <= tol)
        parent[find(static_cast<int>(j))] = find(static_cast<int>(i));
  std::vector<std::vector<int>> by_root(p.size());
  for (size_t i = 0; i < p.size(); ++i)
    by_root[find(static_cast<int>(i))].push_back(static_cast<int>(i));
  std::vector<std::vector<int>> out;
  for (auto& c : by_root)
    if (!c.empty()) out.push_back(c);
  std::sort(out.begin(), out.end(), [](const auto& x, const auto& y) {
    return x.size() != y.size() ? x.size() > y.size() : x.front() < y.front();
  });
  return out;
}

TEST(EuclideanClusters, MatchTheConnectedComponentsOfTheToleranceGraph) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-2.0, 2.0);
  for (int trial = 0; trial < 6; ++trial) {
    std::vector<Eigen::Vector3d> p;
    // Blobs, a thin wall and scattered points, on both sides of zero.
    for (int b = 0; b < 5; ++b) {
      const Eigen::Vector3d c(u(rng), u(rng), u(rng));
      for (int k = 0; k < 40; ++k) p.push_back(c + 0.15 * Eigen::Vector3d(u(rng), u(rng), u(rng)));
    }
    for (int k = 0; k < 120; ++k) p.emplace_back(1.7, 0.5 * u(rng), u(rng));
    for (int k = 0; k < 80; ++k) p.emplace_back(u(rng), u(rng), u(rng));
    for (double tol : {0.1, 0.25, 0.6}) {
      EXPECT_EQ(euclidean_clusters(p, tol), brute_force(p, tol))
          << "trial " << trial << " tol " << tol;
    }
  }
}

TEST(EuclideanClusters, EdgeCases) {
  EXPECT_TRUE(euclidean_clusters({}, 0.25).empty());
  const std::vector<Eigen::Vector3d> two = {{0, 0, 0}, {0.3, 0, 0}};
  EXPECT_EQ(euclidean_clusters(two, 0.25).size(), 2u);
  EXPECT_EQ(euclidean_clusters(two, 0.31).size(), 1u);
  EXPECT_THROW(euclidean_clusters(two, 0.0), Error);
}

}  // namespace
}  // namespace fbd::lidar
