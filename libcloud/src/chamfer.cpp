#include "softgrasp/cloud/chamfer.hpp"

#include <algorithm>
#include <cmath>

#include "softgrasp/core/error.hpp"

namespace softgrasp::cloud {

namespace {

// Mean and max of nearest distances from the columns of `from` to `to`.
std::pair<double, double> one_sided(const Eigen::Matrix3Xd& from, const KdTree& to) {
  double sum = 0.0;
  double worst = 0.0;
  for (Eigen::Index i = 0; i < from.cols(); ++i) {
    const double d = std::sqrt(to.nearest(from.col(i)).squared_distance);
    sum += d;
    worst = std::max(worst, d);
  }
  return {sum / static_cast<double>(from.cols()), worst};
}

ChamferResult combine(std::pair<double, double> ab, std::pair<double, double> ba) {
  ChamferResult r;
  r.a_to_b = ab.first;
  r.max_a_to_b = ab.second;
  r.b_to_a = ba.first;
  r.max_b_to_a = ba.second;
  r.distance = 0.5 * (r.a_to_b + r.b_to_a);
  return r;
}

}  // namespace

ChamferResult chamfer_distance(const KdTree& a, const KdTree& b) {
  if (a.size() == 0 || b.size() == 0) throw core::InputError("chamfer_distance: a point set is empty");
  return combine(one_sided(a.points(), b), one_sided(b.points(), a));
}

ChamferResult chamfer_distance(const Eigen::Matrix3Xd& a, const Eigen::Matrix3Xd& b) {
  if (a.cols() == 0 || b.cols() == 0) throw core::InputError("chamfer_distance: a point set is empty");
  return chamfer_distance(KdTree(a), KdTree(b));
}

ChamferResult chamfer_to_surface(const KdTree& cloud, const SurfaceLocator& surface,
                                 std::span<const fem::Index> surface_nodes, const Eigen::Matrix3Xd& x) {
  if (cloud.size() == 0 || surface_nodes.empty())
    throw core::InputError("chamfer_to_surface: the cloud or surface is empty");
  double sum = 0.0;
  double worst = 0.0;
  const auto& pts = cloud.points();
  for (Eigen::Index i = 0; i < pts.cols(); ++i) {
    const double d = std::sqrt(surface.closest(pts.col(i)).squared_distance);
    sum += d;
    worst = std::max(worst, d);
  }
  const std::pair<double, double> ab{sum / static_cast<double>(pts.cols()), worst};
  sum = 0.0;
  worst = 0.0;
  for (const fem::Index n : surface_nodes) {
    const double d = std::sqrt(cloud.nearest(x.col(n)).squared_distance);
    sum += d;
    worst = std::max(worst, d);
  }
  return combine(ab, {sum / static_cast<double>(surface_nodes.size()), worst});
}

ChamferResult chamfer_to_surface(const Eigen::Matrix3Xd& cloud, const fem::SurfaceMesh& surface,
                                 const Eigen::Matrix3Xd& x) {
  if (cloud.cols() == 0) throw core::InputError("chamfer_to_surface: the cloud is empty");
  return chamfer_to_surface(KdTree(cloud), SurfaceLocator(surface, x), surface.nodes, x);
}

}  // namespace softgrasp::cloud
