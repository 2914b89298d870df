#include "softgrasp/kinematics/forward_kinematics.hpp"

#include <cmath>

namespace softgrasp::kinematics {
namespace {

// Walks the chain once: the TCP pose, and (if `out` is given) the Jacobian,
// whose columns need each joint's axis and origin on the way out and the
// TCP position at the end. Each link is applied by columns, (R, p) ←
// (R R_i, p + R p_i) with R_i and p_i from the DH matrix (dh_link), which
// costs a third of a 4×4 product and keeps R orthonormal to rounding.
Eigen::Isometry3d walk(const ArmModel& model, const JointVector& q, Jacobian* out) noexcept {
  Eigen::Matrix3d r = model.base().linear();
  Eigen::Vector3d p = model.base().translation();
  Eigen::Matrix<double, 3, kNumJoints> axes;
  Eigen::Matrix<double, 3, kNumJoints> origins;
  for (int i = 0; i < kNumJoints; ++i) {
    axes.col(i) = r.col(2);
    origins.col(i) = p;
    const DhParameters& dh = model.joint(i).dh;
    const double theta = q[i] + dh.theta_offset_rad;
    const double ct = std::cos(theta), st = std::sin(theta);
    const double ca = model.cos_alpha()[i], sa = model.sin_alpha()[i];
    const Eigen::Vector3d x = ct * r.col(0) + st * r.col(1);   // R (cθ, sθ, 0)
    const Eigen::Vector3d y = -st * r.col(0) + ct * r.col(1);  // R (−sθ, cθ, 0)
    const Eigen::Vector3d z = r.col(2);
    p += dh.a_m * x + dh.d_m * z;
    r.col(0) = x;
    r.col(1) = ca * y + sa * z;
    r.col(2) = -sa * y + ca * z;
  }
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = r;
  t.translation() = p;
  t = t * model.tool();
  if (out != nullptr) {
    const Eigen::Vector3d tcp = t.translation();
    for (int i = 0; i < kNumJoints; ++i) {
      const Eigen::Vector3d z = axes.col(i);
      out->col(i).head<3>() = z.cross(tcp - origins.col(i));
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
