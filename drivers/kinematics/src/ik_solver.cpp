#include "softgrasp/kinematics/ik_solver.hpp"

#include <cmath>
#include <cstdio>
#include <string>

#include "softgrasp/core/error.hpp"
#include "softgrasp/kinematics/forward_kinematics.hpp"

namespace softgrasp::kinematics {
namespace {

std::string number(double v) {
  char text[32];
  std::snprintf(text, sizeof text, "%.9g", v);
  return text;
}

void require(bool ok, std::string_view field, std::string_view expected, double got) {
  if (!ok) {
    throw core::InputError("ik." + std::string(field) + ": expected " + std::string(expected) + ", got " +
                           number(got));
  }
}

bool positive(double v) { return std::isfinite(v) && v > 0.0; }
bool non_negative(double v) { return std::isfinite(v) && v >= 0.0; }

void check_settings(const IkSettings& s) {
  require(s.max_iterations >= 1, "max_iterations", "an integer >= 1", s.max_iterations);
  require(positive(s.position_tolerance_m), "position_tolerance_m", "a finite value > 0 m",
          s.position_tolerance_m);
  require(positive(s.orientation_tolerance_rad), "orientation_tolerance_rad", "a finite value > 0 rad",
          s.orientation_tolerance_rad);
  require(positive(s.position_weight), "position_weight", "a finite value > 0", s.position_weight);
  require(positive(s.orientation_weight), "orientation_weight", "a finite value > 0 m/rad",
          s.orientation_weight);
  require(positive(s.singular_threshold), "singular_threshold", "a finite value > 0 m", s.singular_threshold);
  require(non_negative(s.max_damping), "max_damping", "a finite value >= 0 m", s.max_damping);
  require(positive(s.max_step_rad), "max_step_rad", "a finite value > 0 rad", s.max_step_rad);
  require(non_negative(s.undamped_step_rad), "undamped_step_rad", "a finite value >= 0 rad",
          s.undamped_step_rad);
  require(non_negative(s.stall_step_rad), "stall_step_rad", "a finite value >= 0 rad", s.stall_step_rad);
  require(non_negative(s.quaternion_norm_tolerance), "quaternion_norm_tolerance", "a finite value >= 0",
          s.quaternion_norm_tolerance);
}

// λ² from σ_min (ik_solver.hpp): zero outside the ε band, rising smoothly to λ_max² at σ_min = 0.
double squared_damping(double sigma_min, const IkSettings& s) noexcept {
  if (sigma_min >= s.singular_threshold) return 0.0;
  const double r = sigma_min / s.singular_threshold;
  return s.max_damping * s.max_damping * (1.0 - r * r);
}

using Vector6 = Eigen::Matrix<double, 6, 1>;

// Σ_i σ_i / (σ_i² + λ²) (u_iᵀ e) along v_i: the coefficients of the DLS step in V.
Vector6 filtered(const Vector6& sigma, const Vector6& projected, double lambda2) noexcept {
  Vector6 out;
  for (int i = 0; i < 6; ++i) {
    const double denominator = sigma[i] * sigma[i] + lambda2;
    out[i] = denominator > 0.0 ? projected[i] * sigma[i] / denominator : 0.0;
  }
  return out;
}

// Whether the undamped step, V Σ⁻¹ Uᵀ e, moves no joint by more than `bound` [rad].
// ‖V c‖∞ ≤ ‖V c‖₂ = ‖c‖₂, so the check needs no product with V.
bool undamped_step_within(const Vector6& sigma, const Vector6& projected, double bound) noexcept {
  double squared = 0.0;
  for (int i = 0; i < 6; ++i) {
    if (!(std::abs(projected[i]) < bound * sigma[i])) return false;
    squared += (projected[i] / sigma[i]) * (projected[i] / sigma[i]);
  }
  return squared <= bound * bound;
}

}  // namespace

std::string_view to_string(IkStatus status) noexcept {
  switch (status) {
    case IkStatus::kConverged:
      return "converged";
    case IkStatus::kNotConverged:
      return "not_converged";
    case IkStatus::kJointLimit:
      return "joint_limit";
    case IkStatus::kInvalidInput:
      return "invalid_input";
  }
  return "unknown";
}

Eigen::Vector3d rotation_vector(const Eigen::Quaterniond& error) noexcept {
  // The shorter of the two equivalent rotations (w ≥ 0), and atan2 rather
  // than acos so that small angles keep their precision.
  const double sign = error.w() < 0.0 ? -1.0 : 1.0;
  const Eigen::Vector3d v = sign * error.vec();
  const double s = v.norm();
  if (s < 1e-300) return 2.0 * v;
  const double angle = 2.0 * std::atan2(s, sign * error.w());
  return (angle / s) * v;
}

IkSolver::IkSolver(const ArmModel& model, const IkSettings& settings) : model_(model), settings_(settings) {
  check_settings(settings);
  weights_ << Eigen::Vector3d::Constant(settings.position_weight),
      Eigen::Vector3d::Constant(settings.orientation_weight);
}

IkResult IkSolver::solve(const Eigen::Vector3d& position_m, const Eigen::Quaterniond& orientation,
                         const JointVector& seed) noexcept {
  IkResult r;
  r.joints = seed;
  const double norm = orientation.norm();
  if (!position_m.allFinite() || !orientation.coeffs().allFinite() || !seed.allFinite() ||
      !(std::abs(norm - 1.0) <= settings_.quaternion_norm_tolerance)) {
    r.status = IkStatus::kInvalidInput;
    return r;
  }
  const Eigen::Quaterniond target(orientation.coeffs() / norm);

  Jacobian j;
  Eigen::Matrix<double, 6, 1> error;
  r.status = IkStatus::kNotConverged;
  for (;;) {
    const Eigen::Isometry3d pose = forward_with_jacobian(model_, r.joints, j);
    error.head<3>() = position_m - pose.translation();
    error.tail<3>() = rotation_vector(target * Eigen::Quaterniond(pose.linear()).conjugate());
    r.position_error_m = error.head<3>().norm();
    r.orientation_error_rad = error.tail<3>().norm();
    if (!error.allFinite()) break;
    if (r.position_error_m <= settings_.position_tolerance_m &&
        r.orientation_error_rad <= settings_.orientation_tolerance_rad) {
      r.status = IkStatus::kConverged;
      break;
    }
    if (r.iterations >= settings_.max_iterations) break;

    svd_.compute(weights_.asDiagonal() * j, Eigen::ComputeFullU | Eigen::ComputeFullV);
    const auto& sigma = svd_.singularValues();  // descending
    r.min_singular_value = sigma[kNumJoints - 1];
    const Eigen::Matrix<double, 6, 1> projected = svd_.matrixU().transpose() * weights_.cwiseProduct(error);
    double lambda2 = squared_damping(r.min_singular_value, settings_);
    // The damping only bounds the step: an undamped step that is small
    // anyway (close to the solution) is taken as it is, which keeps the
    // convergence quadratic inside the singular band.
    if (lambda2 > 0.0 && undamped_step_within(sigma, projected, settings_.undamped_step_rad)) lambda2 = 0.0;
    r.damping = std::sqrt(lambda2);
    JointVector step = svd_.matrixV() * filtered(sigma, projected, lambda2);
    const double largest = step.cwiseAbs().maxCoeff();
    if (largest > settings_.max_step_rad) step *= settings_.max_step_rad / largest;
    if (!(largest > settings_.stall_step_rad)) break;
    r.joints += step;
    ++r.iterations;
  }
  if (r.status == IkStatus::kConverged) {
    r.joint = model_.first_joint_outside_limits(r.joints);
    if (r.joint >= 0) r.status = IkStatus::kJointLimit;
  }
  return r;
}

}  // namespace softgrasp::kinematics
