// The manipulation tick: compliance refresh, holds, progress (converged /
// stalled), and the control step — feature estimate, the control law
// (libcontrol: the step QP with its bounds and scalings), and eq. 9 on the
// model.

#include <algorithm>
#include <cmath>
#include <limits>
#include <string_view>

#include "cycle_math.hpp"
#include "softgrasp/fem/fem_step.hpp"
#include "softgrasp/loop/bounded_text.hpp"
#include "softgrasp/loop/control_cycle.hpp"

namespace softgrasp::loop {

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

  // The control law (libcontrol) with every limit of the cell: the QP over
  // the step, displacement and workspace box, then one common scale for the
  // step, displacement and predicted grasp force balls.
  for (int a = 0; a < num_arms_; ++a)
    grasp_.position.segment<3>(3 * a) = setpoint_[static_cast<std::size_t>(a)];
  const control::Status status = law_->step(snap.jacobian, error_, grasp_, &snap.w_gg_inverse);
  if (status == control::Status::kInvalidInput) {
    ++counters_.qp_failures;
    (void)transition_(Event::kFault, in.now_ns, out, "control QP: invalid data (non-finite J or error)");
    return false;
  }
  if (status != control::Status::kOk) {
    ++counters_.qp_failures;
    const std::string_view what = qp::to_string(law_->result().qp_status);
    (void)transition_(Event::kFault, in.now_ns, out, "control QP failed: %.*s", static_cast<int>(what.size()),
                      what.data());
    return false;
  }
  const std::uint32_t limited = law_->result().limited;
  if ((limited & control::limit::kStep) != 0) out.flags |= flags::kStepLimited;
  if ((limited & control::limit::kDisplacement) != 0) out.flags |= flags::kDisplacementLimited;
  if ((limited & control::limit::kWorkspace) != 0) out.flags |= flags::kWorkspaceLimited;
  if ((limited & control::limit::kForce) != 0) out.flags |= flags::kForceLimited;

  // Eq. 9 on the controller's model with the snapshot's X = K⁻¹ H_gᵀ.
  dx_.noalias() = snap.response_t.transpose() * law_->result().force_increment;
  fem::scatter_add_free(*model_, dx_, 1.0, positions_);
  law_->advance(grasp_);
  for (int a = 0; a < num_arms_; ++a)
    setpoint_[static_cast<std::size_t>(a)] = grasp_.position.segment<3>(3 * a);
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
