// Queries on a surface: closest point / node, farthest-point sampling.

#include <Eigen/Geometry>
#include <cstddef>
#include <limits>

#include "softgrasp/core/error.hpp"
#include "softgrasp/fem/surface.hpp"

namespace softgrasp::fem {

namespace {

void check_positions(const SurfaceMesh& surface, const Eigen::Matrix3Xd& x) {
  SOFTGRASP_INVARIANT(!surface.triangles.empty() && !surface.nodes.empty());
  SOFTGRASP_INVARIANT(surface.nodes.front() >= 0 && surface.nodes.back() < x.cols());
}

}  // namespace

Eigen::Vector3d closest_point_barycentric(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                          const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  const Eigen::Vector3d ab = b - a;
  const Eigen::Vector3d ac = c - a;
  const Eigen::Vector3d ap = p - a;
  const double d1 = ab.dot(ap);
  const double d2 = ac.dot(ap);
  if (d1 <= 0.0 && d2 <= 0.0) return {1.0, 0.0, 0.0};

  const Eigen::Vector3d bp = p - b;
  const double d3 = ab.dot(bp);
  const double d4 = ac.dot(bp);
  if (d3 >= 0.0 && d4 <= d3) return {0.0, 1.0, 0.0};

  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0) {
    const double v = d1 / (d1 - d3);
    return {1.0 - v, v, 0.0};
  }

  const Eigen::Vector3d cp = p - c;
  const double d5 = ab.dot(cp);
  const double d6 = ac.dot(cp);
  if (d6 >= 0.0 && d5 <= d6) return {0.0, 0.0, 1.0};

  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0) {
    const double w = d2 / (d2 - d6);
    return {1.0 - w, 0.0, w};
  }

  const double va = d3 * d6 - d5 * d4;
  if (va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0) {
    const double w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
    return {0.0, 1.0 - w, w};
  }

  const double sum = va + vb + vc;
  if (!(sum > 0.0)) {
    // Degenerate (zero-area) triangle not resolved above: nearest vertex.
    const double da = ap.squaredNorm();
    const double db = bp.squaredNorm();
    const double dc = cp.squaredNorm();
    if (da <= db && da <= dc) return {1.0, 0.0, 0.0};
    if (db <= dc) return {0.0, 1.0, 0.0};
    return {0.0, 0.0, 1.0};
  }
  const double denom = 1.0 / sum;
  const double v = vb * denom;
  const double w = vc * denom;
  return {1.0 - v - w, v, w};
}

SurfacePoint closest_surface_point(const SurfaceMesh& surface, const Eigen::Matrix3Xd& x,
                                   const Eigen::Vector3d& p) {
  check_positions(surface, x);
  SurfacePoint best;
  double best_distance = std::numeric_limits<double>::infinity();
  for (std::size_t t = 0; t < surface.triangles.size(); ++t) {
    const auto& tri = surface.triangles[t];
    const Eigen::Vector3d a = x.col(tri[0]);
    const Eigen::Vector3d b = x.col(tri[1]);
    const Eigen::Vector3d c = x.col(tri[2]);
    const Eigen::Vector3d w = closest_point_barycentric(p, a, b, c);
    const double d = (w(0) * a + w(1) * b + w(2) * c - p).squaredNorm();
    if (d < best_distance) {
      best_distance = d;
      best.triangle = static_cast<Index>(t);
      best.nodes = tri;
      best.barycentric = w;
    }
  }
  return best;
}

Index closest_surface_node(const SurfaceMesh& surface, const Eigen::Matrix3Xd& x, const Eigen::Vector3d& p) {
  check_positions(surface, x);
  Index best = surface.nodes.front();
  double best_distance = std::numeric_limits<double>::infinity();
  for (Index v : surface.nodes) {
    const double d = (x.col(v) - p).squaredNorm();
    if (d < best_distance) {
      best_distance = d;
      best = v;
    }
  }
  return best;
}

std::vector<Index> farthest_point_sampling(const Eigen::Matrix3Xd& x, std::span<const Index> pool,
                                           int count) {
  SOFTGRASP_INVARIANT(count > 0 && static_cast<std::size_t>(count) <= pool.size());
  for (Index v : pool) SOFTGRASP_INVARIANT(v >= 0 && v < x.cols());

  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (Index v : pool) centroid += x.col(v);
  centroid /= static_cast<double>(pool.size());

  // min_distance[i]: squared distance of pool[i] to the chosen set; -1 once
  // chosen, so no pool entry is picked twice.
  std::vector<double> min_distance(pool.size());
  std::size_t pick = 0;
  double pick_distance = -1.0;
  for (std::size_t i = 0; i < pool.size(); ++i) {
    const double d = (x.col(pool[i]) - centroid).squaredNorm();
    if (d > pick_distance) {
      pick_distance = d;
      pick = i;
    }
  }

  std::vector<Index> chosen;
  chosen.reserve(static_cast<std::size_t>(count));
  std::fill(min_distance.begin(), min_distance.end(), std::numeric_limits<double>::infinity());
  while (true) {
    chosen.push_back(pool[pick]);
    min_distance[pick] = -1.0;
    if (chosen.size() == static_cast<std::size_t>(count)) break;
    const Eigen::Vector3d q = x.col(pool[pick]);
    pick_distance = -1.0;
    std::size_t next = 0;
    for (std::size_t i = 0; i < pool.size(); ++i) {
      if (min_distance[i] < 0.0) continue;
      const double d = (x.col(pool[i]) - q).squaredNorm();
      if (d < min_distance[i]) min_distance[i] = d;
      if (min_distance[i] > pick_distance) {
        pick_distance = min_distance[i];
        next = i;
      }
    }
    pick = next;
  }
  return chosen;
}

}  // namespace softgrasp::fem
