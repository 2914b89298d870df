#include "softgrasp/kinematics/ik_solver.hpp"

#include <cmath>
#include <string>

#include "number_text.hpp"
#include "softgrasp/core/error.hpp"
#include "softgrasp/kinematics/forward_kinematics.hpp"

namespace softgrasp::kinematics {
namespace {

void require(bool ok, std::string_view field, std::string_view expected, double got) {
  if (!ok) {
    throw core::InputError("ik." + std::string(field) + ": expected " + std::string(expected) + ", got " +
                           number_text(got));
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

// Whether the undamped step J_wᵀ U Λ⁻¹ c (c = Uᵀ e, Λ = σ²) moves no joint
// by more than `bound` [rad]. ‖·‖∞ ≤ ‖·‖₂ and ‖J_wᵀ U Λ⁻¹ c‖₂² = Σ c_i²/Λ_i,
// so the check needs no product with J_wᵀ.
bool undamped_step_within(const IkSolver::Vector6& sigma2, const IkSolver::Vector6& c,
                          double bound) noexcept {
  double squared = 0.0;
  for (int i = 0; i < 6; ++i) {
    if (!(c[i] * c[i] < bound * bound * sigma2[i])) return false;
    squared += c[i] * c[i] / sigma2[i];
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

JointVector IkSolver::dls_step(const Jacobian& jw, const Vector6& ew, IkResult& r) noexcept {
  // J_w is square, so σ_i² are the eigenvalues of A = J_w J_wᵀ and the DLS
  // step is J_wᵀ (A + λ² I)⁻¹ e. Fast path: a Cholesky factor of A and the
  // bound σ_min² ≥ 1/‖A⁻¹‖_F; when that bound is outside the band the law
  // gives λ = 0 and the step is a Cholesky solve. Otherwise the exact
  // eigen-decomposition decides.
  const Matrix6 a = jw * jw.transpose();
  const double threshold2 = settings_.singular_threshold * settings_.singular_threshold;
  llt_.compute(a);
  if (llt_.info() == Eigen::Success) {
    const double bound = 1.0 / llt_.solve(Matrix6::Identity()).norm();
    if (bound >= threshold2) {
      r.min_singular_value = std::sqrt(bound);
      r.damping = 0.0;
      return jw.transpose() * llt_.solve(ew);
    }
  }
  eigen_.compute(a);
  const Vector6 sigma2 = eigen_.eigenvalues().cwiseMax(0.0);  // ascending
  const Vector6 c = eigen_.eigenvectors().transpose() * ew;
  r.min_singular_value = std::sqrt(sigma2[0]);
  double lambda2 = squared_damping(r.min_singular_value, settings_);
  // The damping only bounds the step: an undamped step that is small
  // anyway (close to the solution) is taken as it is, which keeps the
  // convergence quadratic inside the singular band.
  if (lambda2 > 0.0 && undamped_step_within(sigma2, c, settings_.undamped_step_rad)) lambda2 = 0.0;
  r.damping = std::sqrt(lambda2);
  Vector6 coefficients;
  for (int i = 0; i < 6; ++i) {
    const double denominator = sigma2[i] + lambda2;
    coefficients[i] = denominator > 0.0 ? c[i] / denominator : 0.0;
  }
  return jw.transpose() * (eigen_.eigenvectors() * coefficients);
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
  Vector6 error;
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

    JointVector step = dls_step(weights_.asDiagonal() * j, weights_.cwiseProduct(error), r);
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
