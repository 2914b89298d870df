#include "softgrasp/kinematics/forward_kinematics.hpp"

#include <cmath>

namespace softgrasp::kinematics {
namespace {

// Walks the chain once: the TCP pose, and (if `out` is given) the Jacobian,
// whose columns need each joint's axis and origin on the way out and the
// TCP position at the end.
Eigen::Isometry3d walk(const ArmModel& model, const JointVector& q, Jacobian* out) noexcept {
  Eigen::Isometry3d t = model.base();
  Eigen::Matrix<double, 3, kNumJoints> axes;
  Eigen::Matrix<double, 3, kNumJoints> origins;
  for (int i = 0; i < kNumJoints; ++i) {
    axes.col(i) = t.linear().col(2);
    origins.col(i) = t.translation();
    t = t * dh_link(model.joint(i).dh, q[i]);
  }
  t = t * model.tool();
  if (out != nullptr) {
    const Eigen::Vector3d p = t.translation();
    for (int i = 0; i < kNumJoints; ++i) {
      const Eigen::Vector3d z = axes.col(i);
      out->col(i).head<3>() = z.cross(p - origins.col(i));
      out->col(i).tail<3>() = z;
    }
  }
  return t;
}

}  // namespace

Eigen::Isometry3d dh_link(const DhParameters& dh, double q) noexcept {
  const double theta = q + dh.theta_offset_rad;
  const double ct = std::cos(theta), st = std::sin(theta);
  const double ca = std::cos(dh.alpha_rad), sa = std::sin(dh.alpha_rad);
  Eigen::Isometry3d t;
  t.matrix() << ct, -st * ca, st * sa, dh.a_m * ct,  //
      st, ct * ca, -ct * sa, dh.a_m * st,            //
      0.0, sa, ca, dh.d_m,                           //
      0.0, 0.0, 0.0, 1.0;
  return t;
}

Eigen::Isometry3d forward(const ArmModel& model, const JointVector& q) noexcept {
  return walk(model, q, nullptr);
}

Jacobian jacobian(const ArmModel& model, const JointVector& q) noexcept {
  Jacobian j;
  (void)walk(model, q, &j);
  return j;
}

Eigen::Isometry3d forward_with_jacobian(const ArmModel& model, const JointVector& q, Jacobian& out) noexcept {
  return walk(model, q, &out);
}

}  // namespace softgrasp::kinematics
