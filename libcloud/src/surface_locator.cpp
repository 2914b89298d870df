#include "softgrasp/cloud/surface_locator.hpp"

#include <algorithm>

#include "softgrasp/core/error.hpp"

namespace softgrasp::cloud {

namespace {

constexpr int kLeafSize = 4;

double box_squared_distance(const Eigen::Vector3d& p, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  const Eigen::Vector3d d = (lo - p).cwiseMax(p - hi).cwiseMax(0.0);
  return d.squaredNorm();
}

}  // namespace

SurfaceLocator::SurfaceLocator(const fem::SurfaceMesh& surface, const Eigen::Matrix3Xd& x)
    : triangles_(surface.triangles) {
  SOFTGRASP_INVARIANT(!triangles_.empty());
  update(x);
}

void SurfaceLocator::update(const Eigen::Matrix3Xd& x) {
  x_ = x;
  const auto n = static_cast<int>(triangles_.size());
  order_.resize(static_cast<std::size_t>(n));
  centroids_.resize(static_cast<std::size_t>(n));
  for (int t = 0; t < n; ++t) {
    const auto& tri = triangles_[static_cast<std::size_t>(t)];
    SOFTGRASP_INVARIANT(std::max({tri[0], tri[1], tri[2]}) < x_.cols());
    order_[static_cast<std::size_t>(t)] = t;
    centroids_[static_cast<std::size_t>(t)] = (x_.col(tri[0]) + x_.col(tri[1]) + x_.col(tri[2])) / 3.0;
  }
  nodes_.clear();
  nodes_.reserve(static_cast<std::size_t>(2 * n / kLeafSize + 2));
  build(0, n);
}

int SurfaceLocator::build(int begin, int end) {
  const int idx = static_cast<int>(nodes_.size());
  nodes_.emplace_back();
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector3d hi = -lo;
  Eigen::Vector3d clo = lo;
  Eigen::Vector3d chi = hi;
  for (int i = begin; i < end; ++i) {
    const int t = order_[static_cast<std::size_t>(i)];
    for (const fem::Index v : triangles_[static_cast<std::size_t>(t)]) {
      lo = lo.cwiseMin(x_.col(v));
      hi = hi.cwiseMax(x_.col(v));
    }
    clo = clo.cwiseMin(centroids_[static_cast<std::size_t>(t)]);
    chi = chi.cwiseMax(centroids_[static_cast<std::size_t>(t)]);
  }
  nodes_[static_cast<std::size_t>(idx)].lo = lo;
  nodes_[static_cast<std::size_t>(idx)].hi = hi;
  if (end - begin <= kLeafSize) {
    nodes_[static_cast<std::size_t>(idx)].first = begin;
    nodes_[static_cast<std::size_t>(idx)].count = end - begin;
    return idx;
  }
  // Median split of the centroids along the longest axis of their box.
  int axis = 0;
  (chi - clo).maxCoeff(&axis);
  const int mid = begin + (end - begin) / 2;
  std::nth_element(order_.begin() + begin, order_.begin() + mid, order_.begin() + end, [&](int a, int b) {
    return centroids_[static_cast<std::size_t>(a)][axis] < centroids_[static_cast<std::size_t>(b)][axis];
  });
  const int left = build(begin, mid);
  const int right = build(mid, end);
  nodes_[static_cast<std::size_t>(idx)].left = left;
  nodes_[static_cast<std::size_t>(idx)].right = right;
  return idx;
}

SurfaceHit SurfaceLocator::closest(const Eigen::Vector3d& p) const {
  SurfaceHit best;
  // Depth ≤ log2(T / kLeafSize) + 1; 64 entries cover any mesh that fits in memory.
  std::array<int, 64> stack{};
  int top = 0;
  stack[top++] = 0;
  while (top > 0) {
    const Node& node = nodes_[static_cast<std::size_t>(stack[--top])];
    if (box_squared_distance(p, node.lo, node.hi) > best.squared_distance) continue;
    if (node.count > 0) {
      for (int i = node.first; i < node.first + node.count; ++i) {
        const int t = order_[static_cast<std::size_t>(i)];
        const auto& tri = triangles_[static_cast<std::size_t>(t)];
        const Eigen::Vector3d a = x_.col(tri[0]);
        const Eigen::Vector3d b = x_.col(tri[1]);
        const Eigen::Vector3d c = x_.col(tri[2]);
        const Eigen::Vector3d w = closest_point_barycentric(p, a, b, c);
        const Eigen::Vector3d q = w[0] * a + w[1] * b + w[2] * c;
        const double d2 = (q - p).squaredNorm();
        if (d2 < best.squared_distance || (d2 == best.squared_distance && t < best.point.triangle)) {
          best.point.triangle = t;
          best.point.nodes = tri;
          best.point.barycentric = w;
          best.position = q;
          best.squared_distance = d2;
        }
      }
      continue;
    }
    // Visit the nearer child first (pushed last) so the bound tightens early.
    const Node& l = nodes_[static_cast<std::size_t>(node.left)];
    const Node& r = nodes_[static_cast<std::size_t>(node.right)];
    const double dl = box_squared_distance(p, l.lo, l.hi);
    const double dr = box_squared_distance(p, r.lo, r.hi);
    SOFTGRASP_INVARIANT(top + 2 <= static_cast<int>(stack.size()));
    if (dl <= dr) {
      stack[top++] = node.right;
      stack[top++] = node.left;
    } else {
      stack[top++] = node.left;
      stack[top++] = node.right;
    }
  }
  return best;
}

Eigen::Vector3d SurfaceLocator::triangle_normal(fem::Index t) const {
  const auto& tri = triangles_[static_cast<std::size_t>(t)];
  const Eigen::Vector3d a = x_.col(tri[0]);
  return (x_.col(tri[1]) - a).cross(x_.col(tri[2]) - a).normalized();
}

}  // namespace softgrasp::cloud
