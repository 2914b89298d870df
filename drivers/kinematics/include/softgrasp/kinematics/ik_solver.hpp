#pragma once
// Inverse kinematics of an ArmModel by damped least squares from a seed
// (the measured joint positions): the joint positions that put the TCP at a
// commanded pose in the cell frame, for a driver that asks once per cycle.
//
// Per iteration k, with e = [w_p (p* − p(q)); w_o log(R* R(q)ᵀ)] the
// weighted pose error (log: the rotation vector, cell frame) and
// J_w = diag(w_p I, w_o I) J(q) = U Σ Vᵀ:
//   Δq = Σ_i σ_i / (σ_i² + λ²) v_i u_iᵀ e,   q ← q + Δq
// with the damping of Nakamura & Hanafusa / Chiaverini, from the smallest
// singular value σ_min of J_w:
//   λ² = 0                               if σ_min ≥ ε,
//   λ² = λ_max² (1 − (σ_min / ε)²)       otherwise,
// so away from singularities the step is Gauss–Newton (quadratic
// convergence) and near one ‖Δq‖ stays below ‖e‖ / (2λ). The damping is
// there to bound the step, so it is dropped (λ = 0) when the undamped step
// moves no joint by more than undamped_step_rad: without that, an iterate
// inside the band (σ_min < ε) converges only linearly, at a rate
// λ²/(σ_min² + λ²) per iteration, and a reachable pose near a singularity
// would end kNotConverged at the cap. A step whose largest joint move
// exceeds max_step_rad is scaled down as a whole (its direction kept).
// The step is computed as J_wᵀ (J_w J_wᵀ + λ² I)⁻¹ e (the same Δq): a
// Cholesky solve when a bound shows σ_min ≥ ε, the eigen-decomposition of
// J_w J_wᵀ otherwise (README.md, "Cost").
//
// Joint limits are checked, never enforced: a converged solution with a
// joint outside its limits is refused as kJointLimit naming the joint, not
// clipped (the driver refuses such a command). The iterate is not wrapped
// by 2π either: that would be a different motion.
//
// Real-time contract (the Model/Workspace split: an immutable ArmModel, and
// the solver's own workspace): the constructor copies the model and settings and throws core::InputError for
// bad settings; solve() never allocates and never throws (fixed-size Eigen only, the factorisations are
// members).

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <cstdint>
#include <string_view>

#include "softgrasp/kinematics/arm_model.hpp"

namespace softgrasp::kinematics {

struct IkSettings {
  int max_iterations = 20;                  ///< cap on the iterations per solve (≥ 1)
  double position_tolerance_m = 1e-8;       ///< converged when ‖p* − p‖ ≤ this [m] (> 0) ...
  double orientation_tolerance_rad = 1e-8;  ///< ... and the rotation angle of R* R(q)ᵀ ≤ this [rad] (> 0)
  double position_weight = 1.0;             ///< w_p, dimensionless (> 0)
  /// w_o [m/rad] (> 0): how many metres of position error one radian of
  /// orientation error weighs like.
  double orientation_weight = 0.3;
  double singular_threshold = 0.02;  ///< ε on σ_min of J_w [m] (> 0)
  double max_damping = 0.02;         ///< λ_max [m] (≥ 0)
  double max_step_rad = 0.5;         ///< largest joint move per iteration [rad] (> 0)
  /// No damping when the undamped step moves every joint by less than this
  /// [rad] (≥ 0; 0: always the law above).
  double undamped_step_rad = 0.05;
  /// Stop (kNotConverged) when the largest joint move of a step is below
  /// this [rad] (≥ 0): the iterate has stalled at the closest pose it finds.
  double stall_step_rad = 1e-12;
  double quaternion_norm_tolerance = 1e-6;  ///< |‖q*‖ − 1| allowed before kInvalidInput (≥ 0)
};

enum class IkStatus : std::uint8_t {
  kConverged,     ///< within both tolerances and every joint inside its limits
  kNotConverged,  ///< cap reached or stalled: unreachable, or too far for one call
  kJointLimit,    ///< converged, but IkResult::joint is outside its limits
  kInvalidInput,  ///< non-finite position, quaternion or seed, or a non-unit quaternion
};

[[nodiscard]] std::string_view to_string(IkStatus status) noexcept;

struct IkResult {
  IkStatus status = IkStatus::kInvalidInput;
  /// The last iterate [rad]: the solution with kConverged, for diagnosis
  /// otherwise (the seed with kInvalidInput). Command it only if kConverged.
  JointVector joints = JointVector::Zero();
  double position_error_m = 0.0;       ///< ‖p* − p(joints)‖ [m]
  double orientation_error_rad = 0.0;  ///< angle of R* R(joints)ᵀ [rad]
  int iterations = 0;                  ///< steps taken
  int joint = -1;                      ///< with kJointLimit: the first joint outside its limits (0-based)
  double min_singular_value = 0.0;     ///< σ_min of J_w at the last linearisation [m]
  double damping = 0.0;                ///< λ at the last step [m]
};

class IkSolver {
 public:
  /// Throws core::InputError naming the settings field ("ik.max_iterations: ...").
  explicit IkSolver(const ArmModel& model, const IkSettings& settings = {});

  /// The joint positions that put the TCP at (`position_m`, `orientation`)
  /// in the cell frame, iterating from `seed` [rad]. Allocation-free.
  [[nodiscard]] IkResult solve(const Eigen::Vector3d& position_m, const Eigen::Quaterniond& orientation,
                               const JointVector& seed) noexcept;

  [[nodiscard]] const ArmModel& model() const noexcept { return model_; }
  [[nodiscard]] const IkSettings& settings() const noexcept { return settings_; }

  using Vector6 = Eigen::Matrix<double, 6, 1>;

 private:
  using Matrix6 = Eigen::Matrix<double, 6, 6>;
  // The step Δq for the weighted Jacobian and error; sets r's damping and σ_min.
  [[nodiscard]] JointVector dls_step(const Jacobian& jw, const Vector6& ew, IkResult& r) noexcept;

  ArmModel model_;
  IkSettings settings_;
  Vector6 weights_;
  // The per-iteration workspace.
  Eigen::LLT<Matrix6> llt_;
  Eigen::SelfAdjointEigenSolver<Matrix6> eigen_;
};

/// The rotation vector (axis · angle, angle in [0, π]) of `error` = R* R(q)ᵀ:
/// the orientation error in the frame both rotations are expressed in.
[[nodiscard]] Eigen::Vector3d rotation_vector(const Eigen::Quaterniond& error) noexcept;

}  // namespace softgrasp::kinematics
