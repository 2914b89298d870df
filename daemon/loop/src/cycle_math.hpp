#pragma once
// Small helpers of the cycle's sources (private): units, names, and the
// conversions between the payloads' Vec3 and Eigen.

#include <Eigen/Core>

#include "softgrasp/ipc/payloads.hpp"

namespace softgrasp::loop::detail {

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
