#pragma once
// The control law: one step of the paper's position control of the grasp
// points (eq. 8 and its step QP), the one implementation that the daemon's
// loop (loop::ControlCycle) and every simulated closed loop
// (sim::GraspController) call. docs/loop.md, "The control law", has the
// derivation of the order below and why the scale is common to all arms.
//
// Per step, from J = W_fg W_gg⁻¹ (3 n_f × 3 n_g) and the feature error
// e = δ_f^r − δ̂_f (3 n_f):
//   1. the QP  min_u ½ uᵀ (JᵀJ + ρI) u − (Jᵀe)ᵀ u  (= ½‖J u − e‖² + ½ρ‖u‖²
//      up to a constant) over a box, per axis i of grasp a:
//        |u_i| ≤ step_m                                   (always)
//        |t_i + u_i| ≤ displacement_m                     (displacement_box)
//        workspace_min_m ≤ p_i + u_i ≤ workspace_max_m    (workspace_box)
//      with t the travel since the grasp closed and p the grasp position;
//      0 is always kept inside the box, so the QP is never infeasible;
//   2. one common scale s ∈ [0, 1] for all arms, the largest that keeps per
//      arm a: ‖u_a‖ ≤ step_m and ‖t_a + u_a‖ ≤ displacement_m
//      (norm_scaling), ‖λ_a + (W_gg⁻¹ u)_a‖ ≤ grasp_force_n (force_scaling,
//      λ the grasp force the model has applied so far); Δδ_g = s u and
//      Δλ_g = s W_gg⁻¹ u.
// Which limit shaped the step is reported in Result::limited (limit::k*).
//
// Real-time contract (OSQP / libqp style): the constructor allocates (the
// QP, every buffer) and throws core::InputError; step(), advance(),
// update_limits() and reset() never allocate and never throw, and report
// bad data as a Status.

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <memory>
#include <string_view>

#include "softgrasp/core/error.hpp"
#include "softgrasp/qp/settings.hpp"
#include "softgrasp/qp/status.hpp"

namespace softgrasp::qp {
class ActiveSetSolver;
}

namespace softgrasp::control {

/// Sizes of one law: J has 3 num_features rows and 3 num_grasps columns.
struct Dimensions {
  int num_features = 0;  ///< n_f (≥ 1)
  int num_grasps = 0;    ///< n_g (≥ 1)
};

/// Which limits the law enforces. The daemon's cycle enforces all of them;
/// the paper's closed loop only the per-axis step box (and, optionally, the
/// displacement box), so it switches the others off here.
struct Settings {
  /// ρ, the weight of ‖Δδ_g‖² (dimensionless: J is). It damps the increment,
  /// not the travel, so it does not bias the fixed point.
  double damping = 1e-3;
  /// |t_i + u_i| ≤ Limits::displacement_m per axis (t: travel since the grasp closed).
  bool displacement_box = true;
  /// Limits::workspace_min_m ≤ p_i + u_i ≤ Limits::workspace_max_m per axis.
  bool workspace_box = true;
  /// The step and (with displacement_box) the displacement also as balls
  /// per arm, enforced by the common scale.
  bool norm_scaling = true;
  /// The predicted grasp force ‖λ_a + Δλ_a‖ ≤ Limits::grasp_force_n per arm,
  /// by the common scale; step() then needs W_gg⁻¹.
  bool force_scaling = true;
  qp::Settings qp{};
};

/// The values of the limits (SI). They may change between steps (update_limits()).
struct Limits {
  double step_m = 0.0;          ///< per step and grasp [m] (> 0): per axis, and as a norm with norm_scaling
  double displacement_m = 0.0;  ///< from the grasp point [m] (> 0 with displacement_box)
  std::array<double, 3> workspace_min_m{};  ///< box for the grasp positions [m] (workspace_box: min < max)
  std::array<double, 3> workspace_max_m{};  ///< [m]
  double grasp_force_n = 0.0;               ///< bound on ‖λ_a‖ per arm [N] (> 0 with force_scaling)
};

/// The grasps' state the limits refer to, owned by the caller (grasp a at
/// entries 3a..3a+2 of each vector, 3 n_g entries; make_state() sizes it).
struct GraspState {
  Eigen::VectorXd position;     ///< commanded grasp positions, frame of the workspace box [m]
  Eigen::VectorXd travel;       ///< δ_g − δ_g when the grasp closed [m]
  Eigen::VectorXd grasp_force;  ///< λ_g = Σ Δλ_g the model has applied since the grasp closed [N]

  /// The grasp closed here: travel and grasp force back to zero.
  void close_grasp() noexcept {
    travel.setZero();
    grasp_force.setZero();
  }
};

/// Result::limited: which limit shaped the step.
namespace limit {
inline constexpr std::uint32_t kStep = 1u << 0;          ///< the step ball scaled the step
inline constexpr std::uint32_t kDisplacement = 1u << 1;  ///< the displacement ball scaled the step
inline constexpr std::uint32_t kWorkspace = 1u << 2;     ///< a workspace bound is active in the QP
inline constexpr std::uint32_t kForce = 1u << 3;         ///< the predicted grasp force scaled the step
}  // namespace limit

enum class Status : std::uint8_t {
  kOk,
  /// Wrong sizes, W_gg⁻¹ missing with force_scaling, or data the QP refused
  /// (non-finite J, error or bounds).
  kInvalidInput,
  /// The QP was not solved (Result::qp_status says why).
  kQpFailed,
};

[[nodiscard]] std::string_view to_string(Status status) noexcept;

/// The outcome of the last step().
struct Result {
  Eigen::VectorXd step;             ///< Δδ_g, the command [m], 3 n_g (zero unless the step succeeded)
  Eigen::VectorXd force_increment;  ///< Δλ_g = W_gg⁻¹ Δδ_g [N] (force_scaling; zero otherwise)
  double scale = 1.0;               ///< the common scale applied to the QP's solution
  std::uint32_t limited = 0;        ///< limit::k*
  qp::Status qp_status = qp::Status::solved;
};

class ControlLaw {
 public:
  /// Sets up the QP and every buffer, and warms the QP's solve path once.
  /// Throws core::InputError for bad dimensions, settings or limits (the
  /// message names the field and what was expected).
  ControlLaw(const Dimensions& dimensions, const Settings& settings, const Limits& limits);
  ControlLaw(ControlLaw&&) noexcept;
  ControlLaw& operator=(ControlLaw&&) noexcept;
  ~ControlLaw();

  /// One step for `jacobian` (3 n_f × 3 n_g), `error` (3 n_f, m) and
  /// `state`; `w_gg_inverse` (3 n_g × 3 n_g, N/m) is needed with
  /// force_scaling only. The command is result().step. Allocation-free.
  [[nodiscard]] Status step(const Eigen::MatrixXd& jacobian, const Eigen::VectorXd& error,
                            const GraspState& state, const Eigen::MatrixXd* w_gg_inverse = nullptr) noexcept;
  /// The step was taken: position and travel += Δδ_g, grasp force += Δλ_g.
  void advance(GraspState& state) const noexcept;
  /// New limit values for the next steps; false (nothing changed) if they
  /// are not valid for the settings. Allocation-free.
  bool update_limits(const Limits& limits) noexcept;
  /// Cold QP (no warm start), zero result.
  void reset() noexcept;

  /// A state of the right size, all zero (allocates: setup).
  [[nodiscard]] GraspState make_state() const;

  [[nodiscard]] const Result& result() const noexcept { return result_; }
  [[nodiscard]] const Dimensions& dimensions() const noexcept { return dimensions_; }
  [[nodiscard]] const Settings& settings() const noexcept { return settings_; }
  [[nodiscard]] const Limits& limits() const noexcept { return limits_; }

 private:
  void assemble_box(const GraspState& state) noexcept;
  [[nodiscard]] double common_scale(const GraspState& state, const Eigen::MatrixXd* w_gg_inverse) noexcept;

  Dimensions dimensions_;
  Settings settings_;
  Limits limits_;
  std::unique_ptr<qp::ActiveSetSolver> qp_;
  Eigen::MatrixXd q_;                                             // JᵀJ + ρI
  Eigen::VectorXd c_, lower_, upper_;                             // −Jᵀe; the box
  Eigen::Matrix<std::int8_t, Eigen::Dynamic, 1> workspace_side_;  // box side from the workspace: −1, 0, +1
  Result result_;
};

/// Throws core::InputError unless `limits` are valid for `settings`: the
/// message starts with `who` and names the field.
void check_limits(const Settings& settings, const Limits& limits, std::string_view who = "control limits");

/// The largest s in [0, 1] with ‖p + s d‖ ≤ r. If ‖p‖ > r already, the
/// largest s that does not increase ‖p + s d‖ beyond ‖p‖ (0 if d points
/// outwards, up to the closest approach otherwise): the step may only bring
/// the point back inside. Because the force and the displacement are linear
/// in the step's scale, this closed form serves both balls.
[[nodiscard]] double max_scale_in_ball(const Eigen::Vector3d& p, const Eigen::Vector3d& d, double r) noexcept;

}  // namespace softgrasp::control
