// The manipulation tick: compliance refresh, holds, progress (converged /
// stalled), and the control step — feature estimate, the control QP for
// Δδ_g (paper eq. 8 and §4.3: a small QP with step and workspace bounds),
// the speed / displacement / grasp-force scaling, and eq. 9 on the model.

#include <algorithm>
#include <cmath>
#include <limits>

#include "cycle_math.hpp"
#include "softgrasp/fem/fem_step.hpp"
#include "softgrasp/loop/bounded_text.hpp"
#include "softgrasp/loop/control_cycle.hpp"

namespace softgrasp::loop {

using detail::max_scale_in_ball;
using detail::to_eigen;

void ControlCycle::manipulate_tick_(const CycleInputs& in, CycleOutputs& out) noexcept {
  refresh_compliance_(in, out);
  if (mode_ != Mode::kManipulating) return;  // the update failed: fault
  if (hold_check_(in, out)) return;
  window_elapsed_s_ += config_.period_s;  // the stall window counts active time only
  check_progress_(in, out);
  if (mode_ != Mode::kManipulating) return;  // converged or stalled: hold
  if (!control_step_(in, out)) {
    arm_command_ = ArmCommand::kHold;
    gripper_action_ = ipc::GripperAction::kKeep;
  }
}

void ControlCycle::refresh_compliance_(const CycleInputs& in, CycleOutputs& out) noexcept {
  if (config_.compliance != ComplianceMode::kSynchronous) return;
  if (++ticks_since_update_ < config_.sync_every_ticks) return;
  ticks_since_update_ = 0;
  sync_config_.positions = positions_;
  sync_config_.time_ns = in.now_ns;
  sync_config_.tick = step_;
  const fem::StepStatus st = engine_->compute(sync_config_, sync_snapshot_);
  out.flags |= flags::kComplianceUpdated;
  if (st != fem::StepStatus::kOk) {
    const std::string_view what = fem::to_string(st);
    (void)transition_(Event::kFault, in.now_ns, out, "model update failed: %.*s",
                      static_cast<int>(what.size()), what.data());
  }
}

void ControlCycle::check_progress_(const CycleInputs& in, CycleOutputs& out) noexcept {
  const auto& c = config_.control;
  if ((out.flags & flags::kNewFrame) != 0 && measured_rms_ >= 0.0) {
    if (measured_rms_ <= c.convergence_tolerance_m) {
      (void)transition_(Event::kConverged, in.now_ns, out, "converged: RMS feature error %.3f mm <= %.3f mm",
                        1e3 * measured_rms_, 1e3 * c.convergence_tolerance_m);
      return;
    }
    best_rms_ = std::min(best_rms_, measured_rms_);
  }
  if (window_elapsed_s_ < c.stall_window_s) return;
  const double before = window_start_best_;
  const double gained = std::isfinite(before) ? (before - best_rms_) / before : 1.0;
  if (gained < c.stall_min_decrease) {
    (void)transition_(Event::kStalled, in.now_ns, out,
                      "stalled: best RMS feature error %.3f mm improved by %.2f %% over %.2f s (< %.2f %%)",
                      1e3 * best_rms_, 100.0 * gained, window_elapsed_s_, 100.0 * c.stall_min_decrease);
    return;
  }
  window_start_best_ = best_rms_;
  window_elapsed_s_ = 0.0;
}

bool ControlCycle::control_step_(const CycleInputs& in, CycleOutputs& out) noexcept {
  const ComplianceSnapshot& snap = *snapshot_;
  const Eigen::MatrixXd& j = snap.jacobian;
  const auto& s = config_.safety;
  const Eigen::Index n = u_.size();

  // Feature estimate: the last measurement of each feature moved by what the
  // model predicts since (eq. 9 between camera frames); the model alone for
  // features never seen. e = δ_f^r − δ̂_f.
  for (std::size_t i = 0; i < features_.size(); ++i) {
    const auto k = static_cast<Eigen::Index>(3 * i);
    const Eigen::Vector3d model_now = features_[i].position(positions_);
    const Eigen::Vector3d estimate =
        measured_valid_[i] != 0
            ? Eigen::Vector3d(measured_.segment<3>(k) + model_now - model_at_measurement_.segment<3>(k))
            : model_now;
    error_.segment<3>(k) = target_.segment<3>(k) - estimate;
  }

  // QP: min ½ uᵀ (JᵀJ + ρI) u − (Jᵀe)ᵀ u over the box. J has 3 n_g ≤ 6
  // columns: Q by column dot products (no GEMM blocking buffers).
  for (Eigen::Index a = 0; a < n; ++a) {
    for (Eigen::Index b = a; b < n; ++b) q_(a, b) = q_(b, a) = j.col(a).dot(j.col(b));
    q_(a, a) += config_.damping;
    c_[a] = -j.col(a).dot(error_);
  }
  // Box: per-tick step (per axis), displacement from the grasp point (per
  // axis; the norm is enforced below), workspace box for the new setpoint.
  const double r = s.max_displacement_m;
  for (int a = 0; a < num_arms_; ++a) {
    for (int d = 0; d < 3; ++d) {
      const Eigen::Index i = 3 * a + d;
      double lo = std::max(-step_bound_m_, -r - travel_[i]);
      double hi = std::min(step_bound_m_, r - travel_[i]);
      const double p = setpoint_[static_cast<std::size_t>(a)][d];
      const double ws_lo = s.workspace_min_m[d] - p;
      const double ws_hi = s.workspace_max_m[d] - p;
      workspace_side_[static_cast<std::size_t>(i)] = 0;
      if (ws_lo > lo) {
        lo = ws_lo;
        workspace_side_[static_cast<std::size_t>(i)] = -1;
      }
      if (ws_hi < hi) {
        hi = ws_hi;
        workspace_side_[static_cast<std::size_t>(i)] = 1;
      }
      if (lo > hi) lo = hi = 0.0;
      lower_[i] = std::min(lo, 0.0);  // 0 is always feasible: the setpoint is inside (checked)
      upper_[i] = std::max(hi, 0.0);
    }
  }
  if (!qp_->update_q(q_) || !qp_->update_c(c_) || !qp_->update_bounds(lower_, upper_)) {
    ++counters_.qp_failures;
    (void)transition_(Event::kFault, in.now_ns, out, "control QP: invalid data (non-finite J or error)");
    return false;
  }
  const qp::SolveResult res = qp_->solve();
  if (!qp::is_solved(res.status)) {
    ++counters_.qp_failures;
    const std::string_view what = qp::to_string(res.status);
    (void)transition_(Event::kFault, in.now_ns, out, "control QP failed: %.*s", static_cast<int>(what.size()),
                      what.data());
    return false;
  }
  u_ = qp_->x();
  for (Eigen::Index i = 0; i < n; ++i) {
    const std::int8_t side = workspace_side_[static_cast<std::size_t>(i)];
    if ((side < 0 && u_[i] <= lower_[i] + 1e-15) || (side > 0 && u_[i] >= upper_[i] - 1e-15)) {
      out.flags |= flags::kWorkspaceLimited;
    }
  }

  // Norm bounds, one common scale for all arms (keeps the joint direction):
  // speed / step, displacement from the grasp point, predicted grasp force
  // |λ_g + W_gg⁻¹ Δδ_g| (λ_g: Σ Δλ_g applied to the model by eq. 9).
  double scale = 1.0;
  for (int a = 0; a < num_arms_; ++a) {
    const Eigen::Vector3d ua = u_.segment<3>(3 * a);
    const double norm = ua.norm();
    if (norm > step_bound_m_) {
      scale = std::min(scale, step_bound_m_ / norm);
      out.flags |= flags::kStepLimited;
    }
    const double sd = max_scale_in_ball(travel_.segment<3>(3 * a), ua, r);
    if (sd < 1.0) {
      scale = std::min(scale, sd);
      out.flags |= flags::kDisplacementLimited;
    }
  }
  dlambda_.noalias() = snap.w_gg_inverse * u_;
  for (int a = 0; a < num_arms_; ++a) {
    const double sf =
        max_scale_in_ball(lambda_.segment<3>(3 * a), dlambda_.segment<3>(3 * a), s.max_grasp_force_n);
    if (sf < 1.0) {
      scale = std::min(scale, sf);
      out.flags |= flags::kForceLimited;
    }
  }
  u_ *= scale;
  dlambda_ *= scale;

  // Eq. 9 on the controller's model with the snapshot's X = K⁻¹ H_gᵀ.
  dx_.noalias() = snap.response_t.transpose() * dlambda_;
  fem::scatter_add_free(*model_, dx_, 1.0, positions_);
  lambda_ += dlambda_;
  travel_ += u_;
  for (int a = 0; a < num_arms_; ++a) setpoint_[static_cast<std::size_t>(a)] += u_.segment<3>(3 * a);
  arm_command_ = ArmCommand::kMove;
  gripper_action_ = ipc::GripperAction::kKeep;

  if (config_.compliance == ComplianceMode::kAsynchronous) {
    ModelConfiguration& c = configurations_->back();
    c.positions = positions_;
    c.time_ns = in.now_ns;
    c.tick = step_;
    configurations_->publish();
    last_published_config_tick_ = step_;
  }
  return true;
}

}  // namespace softgrasp::loop
