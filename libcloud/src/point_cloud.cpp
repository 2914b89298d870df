#include "softgrasp/cloud/point_cloud.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "softgrasp/core/error.hpp"

namespace softgrasp::cloud {

double SplitMix64::normal() {
  // 1 − u keeps the logarithm finite (u ∈ [0, 1)).
  const double u1 = 1.0 - uniform();
  const double u2 = uniform();
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
}

Aabb bounding_box(const Eigen::Matrix3Xd& points) {
  SOFTGRASP_INVARIANT(points.cols() > 0);
  return {points.rowwise().minCoeff(), points.rowwise().maxCoeff()};
}

Eigen::Vector3d centroid(const Eigen::Matrix3Xd& points) {
  SOFTGRASP_INVARIANT(points.cols() > 0);
  return points.rowwise().mean();
}

void check_cloud(const PointCloud& cloud) {
  if (cloud.empty()) {
    throw core::InputError(
        fmt::format("{}: the point cloud is empty (no points{})", cloud.source,
                    cloud.dropped_points > 0
                        ? fmt::format(" left after dropping {} non-finite ones", cloud.dropped_points)
                        : std::string()));
  }
  for (Eigen::Index i = 0; i < cloud.size(); ++i) {
    if (!cloud.points.col(i).allFinite()) {
      throw core::InputError(fmt::format("{}: point {} has a non-finite coordinate ({}, {}, {})",
                                         cloud.source, i, cloud.points(0, i), cloud.points(1, i),
                                         cloud.points(2, i)));
    }
  }
}

Eigen::Matrix3Xd thinned(const Eigen::Matrix3Xd& points, Eigen::Index max_points, std::uint64_t seed) {
  SOFTGRASP_INVARIANT(max_points >= 0);
  const Eigen::Index n = points.cols();
  if (n <= max_points) return points;
  // Knuth's algorithm S: keep point i with probability (still needed) / (still left).
  Eigen::Matrix3Xd out(3, max_points);
  SplitMix64 rng(seed);
  Eigen::Index kept = 0;
  for (Eigen::Index i = 0; i < n && kept < max_points; ++i) {
    if (static_cast<double>(n - i) * rng.uniform() < static_cast<double>(max_points - kept)) {
      out.col(kept++) = points.col(i);
    }
  }
  SOFTGRASP_INVARIANT(kept == max_points);
  return out;
}

Eigen::Matrix3Xd transformed(const Eigen::Matrix3Xd& points, const Eigen::Isometry3d& transform) {
  Eigen::Matrix3Xd out = (transform.linear() * points).colwise() + transform.translation();
  return out;
}

std::vector<fem::SurfacePoint> sample_surface_points(const fem::SurfaceMesh& surface,
                                                     const Eigen::Matrix3Xd& x, int count,
                                                     std::uint64_t seed) {
  SOFTGRASP_INVARIANT(count >= 0 && !surface.triangles.empty());
  // Cumulative areas at positions x, then inverse-CDF sampling of the
  // triangle and the square-root map for a uniform point inside it.
  std::vector<double> cumulative(surface.triangles.size());
  double total = 0.0;
  for (std::size_t t = 0; t < surface.triangles.size(); ++t) {
    const auto& tri = surface.triangles[t];
    const Eigen::Vector3d a = x.col(tri[0]);
    total += 0.5 * (x.col(tri[1]) - a).cross(x.col(tri[2]) - a).norm();
    cumulative[t] = total;
  }
  SplitMix64 rng(seed);
  std::vector<fem::SurfacePoint> out;
  out.reserve(static_cast<std::size_t>(count));
  for (int i = 0; i < count; ++i) {
    const double r = rng.uniform() * total;
    const auto it = std::upper_bound(cumulative.begin(), cumulative.end(), r);
    const auto t = static_cast<std::size_t>(std::min<std::ptrdiff_t>(
        it - cumulative.begin(), static_cast<std::ptrdiff_t>(cumulative.size()) - 1));
    const double s = std::sqrt(rng.uniform());
    const double v = rng.uniform();
    fem::SurfacePoint p;
    p.triangle = static_cast<fem::Index>(t);
    p.nodes = surface.triangles[t];
    p.barycentric = Eigen::Vector3d(1.0 - s, s * (1.0 - v), s * v);
    out.push_back(p);
  }
  return out;
}

Eigen::Matrix3Xd surface_point_positions(const std::vector<fem::SurfacePoint>& points,
                                         const Eigen::Matrix3Xd& x) {
  Eigen::Matrix3Xd out(3, static_cast<Eigen::Index>(points.size()));
  for (std::size_t i = 0; i < points.size(); ++i) {
    const auto& p = points[i];
    out.col(static_cast<Eigen::Index>(i)) = p.barycentric[0] * x.col(p.nodes[0]) +
                                            p.barycentric[1] * x.col(p.nodes[1]) +
                                            p.barycentric[2] * x.col(p.nodes[2]);
  }
  return out;
}

}  // namespace softgrasp::cloud
