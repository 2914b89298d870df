#include "softgrasp/kinematics/arm_model.hpp"

#include <cmath>
#include <string>

#include "number_text.hpp"
#include "softgrasp/core/error.hpp"

namespace softgrasp::kinematics {
namespace {

// Rotation parts further than this from orthonormal are not rigid transforms.
constexpr double kRotationTolerance = 1e-9;

std::string where(std::string_view prefix, std::string_view field) {
  return std::string(prefix) + "." + std::string(field) + ": ";
}

[[noreturn]] void fail(std::string_view prefix, std::string_view field, std::string_view expected,
                       double got) {
  throw core::InputError(where(prefix, field) + "expected " + std::string(expected) + ", got " +
                         number_text(got));
}

void check_finite(std::string_view prefix, const std::string& field, double value) {
  if (!std::isfinite(value)) fail(prefix, field, "a finite value", value);
}

void check_positive(std::string_view prefix, const std::string& field, double value, std::string_view unit) {
  if (!std::isfinite(value) || !(value > 0.0))
    fail(prefix, field, "a finite value > 0 " + std::string(unit), value);
}

void check_rigid(std::string_view prefix, std::string_view field, const Eigen::Isometry3d& t) {
  const Eigen::Matrix4d& m = t.matrix();
  if (!m.allFinite()) {
    throw core::InputError(where(prefix, field) + "expected a rigid transform with finite entries");
  }
  const Eigen::Matrix3d r = m.topLeftCorner<3, 3>();
  const double off = (r.transpose() * r - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  if (off > kRotationTolerance || r.determinant() < 0.0) {
    throw core::InputError(where(prefix, field) +
                           "expected a rotation part that is orthonormal with determinant +1, off by " +
                           number_text(off));
  }
  if (m.row(3) != Eigen::RowVector4d(0.0, 0.0, 0.0, 1.0)) {
    throw core::InputError(where(prefix, field) + "expected a last row of 0 0 0 1");
  }
}

void check_joint(std::string_view prefix, std::size_t i, const JointParameters& j) {
  const std::string at = "joints[" + std::to_string(i) + "].";
  check_finite(prefix, at + "dh.a_m", j.dh.a_m);
  check_finite(prefix, at + "dh.alpha_rad", j.dh.alpha_rad);
  check_finite(prefix, at + "dh.d_m", j.dh.d_m);
  check_finite(prefix, at + "dh.theta_offset_rad", j.dh.theta_offset_rad);
  check_finite(prefix, at + "upper_rad", j.upper_rad);
  if (!std::isfinite(j.lower_rad) || !(j.lower_rad < j.upper_rad)) {
    fail(prefix, at + "lower_rad", "a finite value below upper_rad (" + number_text(j.upper_rad) + ")",
         j.lower_rad);
  }
  check_positive(prefix, at + "max_speed_rad_s", j.max_speed_rad_s, "rad/s");
  check_positive(prefix, at + "max_acceleration_rad_s2", j.max_acceleration_rad_s2, "rad/s^2");
}

}  // namespace

ArmModel::ArmModel(const ArmParameters& parameters, std::string_view field_prefix) : parameters_(parameters) {
  for (std::size_t i = 0; i < parameters.joints.size(); ++i)
    check_joint(field_prefix, i, parameters.joints[i]);
  check_rigid(field_prefix, "tool", parameters.tool);
  check_rigid(field_prefix, "base", parameters.base);
  for (int i = 0; i < kNumJoints; ++i) {
    const JointParameters& j = joint(i);
    lower_rad_[i] = j.lower_rad;
    upper_rad_[i] = j.upper_rad;
    max_speed_rad_s_[i] = j.max_speed_rad_s;
    max_acceleration_rad_s2_[i] = j.max_acceleration_rad_s2;
    cos_alpha_[i] = std::cos(j.dh.alpha_rad);
    sin_alpha_[i] = std::sin(j.dh.alpha_rad);
  }
}

int ArmModel::first_joint_outside_limits(const JointVector& q) const noexcept {
  for (int i = 0; i < kNumJoints; ++i) {
    if (!(q[i] >= lower_rad_[i] && q[i] <= upper_rad_[i])) return i;
  }
  return -1;
}

}  // namespace softgrasp::kinematics
