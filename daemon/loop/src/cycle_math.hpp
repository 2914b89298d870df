#pragma once
// Small helpers of the cycle's sources (private).

#include <Eigen/Core>
#include <algorithm>
#include <cmath>

#include "softgrasp/ipc/payloads.hpp"

namespace softgrasp::loop::detail {

/// The largest s in [0, 1] with |p + s d| ≤ r. If |p| > r already, the
/// largest s that does not increase |p + s d| beyond |p| (0 if d points
/// outwards, up to the closest approach otherwise): the step may only
/// bring the point back inside.
inline double max_scale_in_ball(const Eigen::Vector3d& p, const Eigen::Vector3d& d, double r) noexcept {
  const double a = d.squaredNorm();
  if (a <= 0.0) return 1.0;
  const double b = p.dot(d);
  const double c = p.squaredNorm() - r * r;
  if (c > 0.0) return b < 0.0 ? std::min(1.0, -b / a) : 0.0;
  if ((p + d).squaredNorm() <= r * r) return 1.0;
  const double disc = std::max(0.0, b * b - a * c);
  return std::clamp((-b + std::sqrt(disc)) / a, 0.0, 1.0);
}

inline double ms(double s) noexcept { return 1e3 * s; }

inline const char* grasp_state_name(ipc::GraspState s) noexcept {
  switch (s) {
    case ipc::GraspState::kUnknown:
      return "unknown";
    case ipc::GraspState::kOpen:
      return "open";
    case ipc::GraspState::kClosing:
      return "closing";
    case ipc::GraspState::kGrasped:
      return "grasped";
    case ipc::GraspState::kClosedEmpty:
      return "closed_empty";
    case ipc::GraspState::kOpening:
      return "opening";
  }
  return "?";
}

inline Eigen::Vector3d to_eigen(const ipc::Vec3& v) noexcept { return {v.x, v.y, v.z}; }
inline ipc::Vec3 to_vec3(const Eigen::Vector3d& v) noexcept { return {v.x(), v.y(), v.z()}; }

}  // namespace softgrasp::loop::detail
