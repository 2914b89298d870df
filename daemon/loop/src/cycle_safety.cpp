// ControlCycle: the per-tick safety checks (arms, overruns, command ring,
// grasp held, gripper in the workspace) and the holds (observation,
// compliance age). docs/loop.md, "Safety", lists each with its test.

#include <algorithm>
#include <cmath>
#include <limits>

#include "cycle_math.hpp"
#include "softgrasp/loop/bounded_text.hpp"
#include "softgrasp/loop/control_cycle.hpp"

namespace softgrasp::loop {

using detail::grasp_state_name;
using detail::ms;
using detail::to_eigen;
using detail::to_vec3;
using messages::CommandKind;

bool ControlCycle::arms_ok_(const CycleInputs& in, messages::BoundedText* why) const noexcept {
  for (int a = 0; a < num_arms_; ++a) {
    const ipc::ArmState* arm = in.arm[static_cast<std::size_t>(a)];
    const InputStatus st = in.arm_status[static_cast<std::size_t>(a)];
    if (arm == nullptr || st != InputStatus::kFresh) {
      if (why != nullptr)
        set_text(*why, "arm %d state %s", a, to_string(arm == nullptr ? InputStatus::kAbsent : st));
      return false;
    }
    const double age_s = 1e-9 * static_cast<double>(in.now_ns - arm->time_ns);
    if (age_s > config_.safety.arm_state_timeout_s) {
      if (why != nullptr) {
        set_text(*why, "arm %d state too old (%.1f ms > %.1f ms)", a, ms(age_s),
                 ms(config_.safety.arm_state_timeout_s));
      }
      return false;
    }
    if (arm->fault_bits != 0 || arm->driver_state == ipc::DriverState::kFault) {
      if (why != nullptr) set_text(*why, "arm %d reports a fault (fault bits 0x%x)", a, arm->fault_bits);
      return false;
    }
  }
  return true;
}

void ControlCycle::check_faults_(const CycleInputs& in, CycleOutputs& out) noexcept {
  const std::uint64_t drops = in.command_drops;
  const bool dropped = drops > last_command_drops_;
  last_command_drops_ = drops;
  if (mode_ == Mode::kFault) return;
  if (in.consecutive_overruns > config_.safety.max_consecutive_overruns) {
    (void)transition_(Event::kFault, in.now_ns, out, "persistent overruns: %u in a row > %u",
                      in.consecutive_overruns, config_.safety.max_consecutive_overruns);
    return;
  }
  messages::BoundedText why;
  if (!is_engaged(mode_)) {
    if (!arms_ok_(in, nullptr)) out.flags |= flags::kArmNotReady;
    return;
  }
  if (!arms_ok_(in, &why)) {
    (void)transition_(Event::kFault, in.now_ns, out, "%s: holding", why.chars.data());
    return;
  }
  if (dropped) {
    (void)transition_(Event::kFault, in.now_ns, out,
                      "gripper command ring full: %llu command(s) dropped (arm driver not consuming)",
                      static_cast<unsigned long long>(drops));
    return;
  }
  const bool grasp_held = mode_ == Mode::kManipulating || mode_ == Mode::kConverged ||
                          mode_ == Mode::kStalled ||
                          (mode_ == Mode::kPaused && paused_from_ == Mode::kManipulating);
  for (int a = 0; grasp_held && a < num_arms_; ++a) {
    const ipc::GraspState g = in.arm[static_cast<std::size_t>(a)]->grasp_state;
    if (g != ipc::GraspState::kGrasped) {
      (void)transition_(Event::kFault, in.now_ns, out, "grasp lost: arm %d reports %s", a,
                        grasp_state_name(g));
      return;
    }
  }
  for (int a = 0; a < num_arms_; ++a) {
    const Eigen::Vector3d p = to_eigen(in.arm[static_cast<std::size_t>(a)]->gripper_position_m);
    for (int d = 0; d < 3; ++d) {
      if (p[d] < config_.safety.workspace_min_m[d] || p[d] > config_.safety.workspace_max_m[d]) {
        (void)transition_(Event::kFault, in.now_ns, out,
                          "gripper of arm %d outside the workspace box (axis %d: %.4f m)", a, d, p[d]);
        return;
      }
    }
  }
}

bool ControlCycle::hold_check_(const CycleInputs& in, CycleOutputs& out) noexcept {
  const bool hold_obs = !observation_ok_;
  const double age_s = 1e-9 * static_cast<double>(in.now_ns - snapshot_->config_time_ns);
  // A snapshot of the newest configuration the cycle published is current
  // however old: the model has not moved since, so W has nothing to lag
  // behind (a cycle that waited in planned would otherwise hold for ever,
  // since it publishes configurations only when its model moves).
  const bool current = snapshot_->config_tick == last_published_config_tick_;
  const bool hold_comp = mode_ == Mode::kManipulating && !current && age_s > config_.max_compliance_age_s;
  if (hold_obs != holding_observation_) {
    if (hold_obs) {
      const double obs_age = in.observation != nullptr
                                 ? 1e-9 * static_cast<double>(in.now_ns - in.observation->capture_time_ns)
                                 : 0.0;
      note_(in.now_ns, out, "hold: observation %s (age %.1f ms, limit %.1f ms)",
            to_string(in.observation_status), ms(obs_age), ms(config_.safety.observation_timeout_s));
    } else {
      note_(in.now_ns, out, "resume: observation fresh");
    }
    holding_observation_ = hold_obs;
  }
  if (hold_comp != holding_compliance_) {
    if (hold_comp) {
      note_(in.now_ns, out, "hold: compliance snapshot %.1f ms old (limit %.1f ms): updater not keeping up",
            ms(age_s), ms(config_.max_compliance_age_s));
    } else {
      note_(in.now_ns, out, "resume: compliance snapshot %.1f ms old", ms(age_s));
    }
    holding_compliance_ = hold_comp;
  }
  if (hold_obs) out.flags |= flags::kHoldObservation;
  if (hold_comp) out.flags |= flags::kHoldCompliance;
  if (!hold_obs && !hold_comp) return false;
  arm_command_ = ArmCommand::kHold;
  gripper_action_ = ipc::GripperAction::kKeep;
  return true;
}

}  // namespace softgrasp::loop
