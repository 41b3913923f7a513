#include "fbd/lidar/euclidean_clusters.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <numeric>
#include <unordered_map>

#include "fbd/core/error.h"

namespace fbd::lidar {
namespace {

struct UnionFind {
  std::vector<int> parent;
  explicit UnionFind(size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0); }
  int find(int a) {
    while (parent[static_cast<size_t>(a)] != a) {
      parent[static_cast<size_t>(a)] = parent[static_cast<size_t>(parent[static_cast<size_t>(a)])];
      a = parent[static_cast<size_t>(a)];
    }
    return a;
  }
  void join(int a, int b) {
    a = find(a), b = find(b);
    if (a != b) parent[static_cast<size_t>(std::max(a, b))] = std::min(a, b);
  }
};

// 21 bits per axis.
uint64_t cell_key(int64_t x, int64_t y, int64_t z) {
  auto f = [](int64_t c) { return static_cast<uint64_t>(c + (1 << 20)) & 0x1FFFFF; };
  return f(x) | (f(y) << 21) | (f(z) << 42);
}

}  // namespace

std::vector<std::vector<int>> euclidean_clusters(const std::vector<Eigen::Vector3d>& points,
                                                 double tolerance_m) {
  if (!(tolerance_m > 0)) throw_input_error("clustering", "tolerance must be > 0");
  // Cells of side tol/√3: any two points of a cell are within the tolerance.
  const double side = tolerance_m / std::sqrt(3.0);
  const double tol2 = tolerance_m * tolerance_m;
  std::unordered_map<uint64_t, int> cell_of_key;
  cell_of_key.reserve(points.size());
  std::vector<std::array<int64_t, 3>> cell_xyz;
  std::vector<std::vector<int>> members;
  for (size_t i = 0; i < points.size(); ++i) {
    const std::array<int64_t, 3> c = {static_cast<int64_t>(std::floor(points[i].x() / side)),
                                      static_cast<int64_t>(std::floor(points[i].y() / side)),
                                      static_cast<int64_t>(std::floor(points[i].z() / side))};
    auto [it, inserted] =
        cell_of_key.emplace(cell_key(c[0], c[1], c[2]), static_cast<int>(members.size()));
    if (inserted) {
      cell_xyz.push_back(c);
      members.emplace_back();
    }
    members[static_cast<size_t>(it->second)].push_back(static_cast<int>(i));
  }
  // Points of cells up to two apart can be within the tolerance (√3 sides).
  UnionFind uf(members.size());
  for (size_t a = 0; a < members.size(); ++a) {
    const auto& ca = cell_xyz[a];
    for (int dx = -2; dx <= 2; ++dx)
      for (int dy = -2; dy <= 2; ++dy)
        for (int dz = -2; dz <= 2; ++dz) {
          // The gap between the two cells' boxes must not exceed the tolerance.
          auto gap = [&](int d) { return std::max(0, std::abs(d) - 1) * side; };
          if (gap(dx) * gap(dx) + gap(dy) * gap(dy) + gap(dz) * gap(dz) > tol2) continue;
          const auto it = cell_of_key.find(cell_key(ca[0] + dx, ca[1] + dy, ca[2] + dz));
          if (it == cell_of_key.end() || static_cast<size_t>(it->second) <= a) continue;
          const int b = it->second;
          if (uf.find(static_cast<int>(a)) == uf.find(b)) continue;
          bool close = false;
          for (int i : members[a]) {
            for (int j : members[static_cast<size_t>(b)])
              if ((points[static_cast<size_t>(i)] - points[static_cast<size_t>(j)]).squaredNorm() <=
                  tol2) {
                close = true;
                break;
              }
            if (close) break;
          }
          if (close) uf.join(static_cast<int>(a), b);
        }
  }
  std::unordered_map<int, size_t> cluster_of_root;
  std::vector<std::vector<int>> clusters;
  for (size_t a = 0; a < members.size(); ++a) {
    const int root = uf.find(static_cast<int>(a));
    auto [it, inserted] = cluster_of_root.emplace(root, clusters.size());
    if (inserted) clusters.emplace_back();
    auto& c = clusters[it->second];
    c.insert(c.end(), members[a].begin(), members[a].end());
  }
  for (auto& c : clusters) std::sort(c.begin(), c.end());
  std::sort(clusters.begin(), clusters.end(), [](const auto& x, const auto& y) {
    return x.size() != y.size() ? x.size() > y.size() : x.front() < y.front();
  });
  return clusters;
}

}  // namespace fbd::lidar
