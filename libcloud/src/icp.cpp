#include "softgrasp/cloud/icp.hpp"

#include <fmt/format.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <functional>

#include "softgrasp/cloud/kd_tree.hpp"
#include "softgrasp/cloud/surface_locator.hpp"
#include "softgrasp/core/error.hpp"

namespace softgrasp::cloud {

namespace {

struct Pair {
  Eigen::Vector3d p;  // transformed source point
  Eigen::Vector3d q;  // its correspondence on the target
  Eigen::Vector3d n;  // unit target normal at q
  double distance = 0.0;
};

// Finds q and n for a (transformed) source point; false if there is none.
using Correspond = std::function<bool(const Eigen::Vector3d& p, Eigen::Vector3d& q, Eigen::Vector3d& n)>;

void check_options(const IcpOptions& o) {
  if (o.max_iterations < 1) throw core::InputError("IcpOptions.max_iterations: expected ≥ 1");
  if (!(o.tolerance > 0.0)) throw core::InputError("IcpOptions.tolerance: expected > 0 m");
  if (!(o.max_correspondence_distance >= 0.0)) {
    throw core::InputError("IcpOptions.max_correspondence_distance: expected ≥ 0 m (0 = no limit)");
  }
  if (!(o.trim_fraction >= 0.0 && o.trim_fraction <= 0.9)) {
    throw core::InputError(
        fmt::format("IcpOptions.trim_fraction: expected a value in [0, 0.9], got {}", o.trim_fraction));
  }
  if (!(o.huber_delta >= 0.0)) throw core::InputError("IcpOptions.huber_delta: expected ≥ 0 m (0 = off)");
  if (o.min_correspondences < 6)
    throw core::InputError("IcpOptions.min_correspondences: expected ≥ 6 (6 unknowns)");
}

void gather(const Eigen::Matrix3Xd& source, const Eigen::Isometry3d& transform, const IcpOptions& o,
            const Correspond& correspond, std::vector<Pair>& pairs) {
  pairs.clear();
  for (Eigen::Index i = 0; i < source.cols(); ++i) {
    Pair pr;
    pr.p = transform * Eigen::Vector3d(source.col(i));
    if (!correspond(pr.p, pr.q, pr.n)) continue;
    pr.distance = (pr.p - pr.q).norm();
    if (o.max_correspondence_distance > 0.0 && pr.distance > o.max_correspondence_distance) continue;
    pairs.push_back(pr);
  }
  if (o.trim_fraction > 0.0 && !pairs.empty()) {
    const auto keep =
        static_cast<std::size_t>(std::ceil((1.0 - o.trim_fraction) * static_cast<double>(pairs.size())));
    if (keep < pairs.size()) {
      std::nth_element(pairs.begin(), pairs.begin() + static_cast<std::ptrdiff_t>(keep), pairs.end(),
                       [](const Pair& a, const Pair& b) { return a.distance < b.distance; });
      pairs.resize(keep);
    }
  }
}

double huber_weight(double r, double delta) {
  if (delta <= 0.0 || std::abs(r) <= delta) return 1.0;
  return delta / std::abs(r);
}

IcpResult run_icp(const Eigen::Matrix3Xd& source, const IcpOptions& o, const Correspond& correspond) {
  check_options(o);
  if (source.cols() == 0) throw core::InputError("ICP: the source cloud is empty");
  IcpResult result;
  Eigen::Isometry3d transform = o.initial;
  std::vector<Pair> pairs;
  pairs.reserve(static_cast<std::size_t>(source.cols()));
  result.stop = IcpStop::kMaxIterations;
  for (int iter = 0; iter < o.max_iterations; ++iter) {
    gather(source, transform, o, correspond, pairs);
    if (static_cast<int>(pairs.size()) < o.min_correspondences) {
      result.stop = IcpStop::kTooFewCorrespondences;
      break;
    }
    double sq = 0.0;
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    for (const Pair& pr : pairs) {
      sq += pr.distance * pr.distance;
      c += pr.p;
    }
    result.rms_history.push_back(std::sqrt(sq / static_cast<double>(pairs.size())));
    // Linearise about the centroid c of the used points (rotation about c)
    // so rotation and translation unknowns are decoupled and well scaled.
    c /= static_cast<double>(pairs.size());
    Eigen::Matrix<double, 6, 6> a = Eigen::Matrix<double, 6, 6>::Zero();
    Eigen::Matrix<double, 6, 1> b = Eigen::Matrix<double, 6, 1>::Zero();
    double radius = 0.0;
    for (const Pair& pr : pairs) {
      const double r0 = pr.n.dot(pr.p - pr.q);
      const double w = huber_weight(r0, o.huber_delta);
      Eigen::Matrix<double, 6, 1> j;
      j.head<3>() = (pr.p - c).cross(pr.n);
      j.tail<3>() = pr.n;
      a.noalias() += w * j * j.transpose();
      b.noalias() += w * r0 * j;
      radius = std::max(radius, (pr.p - c).norm());
    }
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 6, 6>> eig(a);
    const double top = eig.eigenvalues().maxCoeff();
    if (eig.eigenvalues().minCoeff() < 1e-10 * top) a.diagonal().array() += 1e-6 * top;
    const Eigen::Matrix<double, 6, 1> x = a.ldlt().solve(-b);
    const Eigen::Vector3d omega = x.head<3>();
    const Eigen::Vector3d t = x.tail<3>();
    const double angle = omega.norm();
    const Eigen::Matrix3d rot = angle > 0.0 ? Eigen::AngleAxisd(angle, omega / angle).toRotationMatrix()
                                            : Eigen::Matrix3d::Identity();
    Eigen::Isometry3d inc = Eigen::Isometry3d::Identity();
    inc.linear() = rot;
    inc.translation() = c + t - rot * c;
    transform = inc * transform;
    // Re-orthonormalise so round-off never accumulates into a non-rotation.
    const Eigen::Quaterniond q(transform.linear());
    transform.linear() = q.normalized().toRotationMatrix();
    result.iterations = iter + 1;
    result.last_update = t.norm() + angle * radius;
    if (result.last_update < o.tolerance) {
      result.stop = IcpStop::kConverged;
      break;
    }
  }
  result.transform = transform;
  gather(source, transform, o, correspond, pairs);
  double p2p = 0.0;
  double p2l = 0.0;
  for (const Pair& pr : pairs) {
    p2p += pr.distance * pr.distance;
    const double r = pr.n.dot(pr.p - pr.q);
    p2l += r * r;
  }
  const double used = std::max<double>(1.0, static_cast<double>(pairs.size()));
  result.rms_point_to_point = std::sqrt(p2p / used);
  result.rms_point_to_plane = std::sqrt(p2l / used);
  result.inlier_fraction = static_cast<double>(pairs.size()) / static_cast<double>(source.cols());
  result.message = fmt::format(
      "ICP {} after {} iteration(s): RMS point-to-point {:.3g} m, point-to-plane {:.3g} m, "
      "{:.1f} % of the points used",
      to_string(result.stop), result.iterations, result.rms_point_to_point, result.rms_point_to_plane,
      100.0 * result.inlier_fraction);
  return result;
}

}  // namespace

std::string_view to_string(IcpStop stop) {
  switch (stop) {
    case IcpStop::kConverged:
      return "converged";
    case IcpStop::kMaxIterations:
      return "stopped at the iteration limit";
    case IcpStop::kTooFewCorrespondences:
      return "stopped: too few correspondences";
  }
  return "?";
}

IcpResult icp_to_surface(const Eigen::Matrix3Xd& source, const fem::SurfaceMesh& surface,
                         const Eigen::Matrix3Xd& x, const IcpOptions& options) {
  if (surface.triangles.empty()) throw core::InputError("ICP: the target surface has no triangles");
  const SurfaceLocator locator(surface, x);
  return run_icp(source, options, [&](const Eigen::Vector3d& p, Eigen::Vector3d& q, Eigen::Vector3d& n) {
    const SurfaceHit hit = locator.closest(p);
    q = hit.position;
    // Inside a triangle the distance gradient is the face normal; on an edge
    // or vertex region it is the direction from q to p (the face normal of
    // one adjacent triangle would be arbitrary there).
    const bool interior = (hit.point.barycentric.array() > 0.0).all();
    const Eigen::Vector3d d = p - q;
    n = (interior || d.norm() < 1e-12) ? locator.triangle_normal(hit.point.triangle)
                                       : Eigen::Vector3d(d.normalized());
    return true;
  });
}

IcpResult icp_to_points(const Eigen::Matrix3Xd& source, const Eigen::Matrix3Xd& target,
                        const IcpOptions& options, const Eigen::Matrix3Xd& target_normals) {
  if (target.cols() < 3) throw core::InputError("ICP: the target cloud needs at least 3 points");
  if (target_normals.cols() != 0 && target_normals.cols() != target.cols()) {
    throw core::InputError(
        fmt::format("ICP: {} target normals for {} target points", target_normals.cols(), target.cols()));
  }
  if (target_normals.cols() == 0 && options.normal_neighbours < 3) {
    throw core::InputError("IcpOptions.normal_neighbours: expected ≥ 3");
  }
  const KdTree tree(target);
  const Eigen::Matrix3Xd normals =
      target_normals.cols() == 0 ? estimate_normals(tree, options.normal_neighbours) : target_normals;
  return run_icp(source, options, [&](const Eigen::Vector3d& p, Eigen::Vector3d& q, Eigen::Vector3d& n) {
    const KdTree::Neighbor nn = tree.nearest(p);
    if (nn.index < 0) return false;
    q = target.col(nn.index);
    n = normals.col(nn.index).normalized();
    return true;
  });
}

}  // namespace softgrasp::cloud
