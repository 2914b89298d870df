#include "safety_gate.hpp"

#include "cycle_math.hpp"
#include "softgrasp/loop/bounded_text.hpp"

namespace softgrasp::loop::detail {

SafetyGate::SafetyGate(const config::SafetyLimits& limits, double max_compliance_age_s, int num_arms) noexcept
    : limits_(limits), max_compliance_age_s_(max_compliance_age_s), num_arms_(num_arms) {}

void SafetyGate::read(const CycleInputs& in) noexcept {
  const ipc::KeyPointObservation* obs = in.observation;
  observation_ok_ = false;
  if (obs == nullptr || in.observation_status != InputStatus::kFresh) return;
  const double age_s = 1e-9 * static_cast<double>(in.now_ns - obs->capture_time_ns);
  observation_ok_ = age_s <= limits_.observation_timeout_s;
}

bool SafetyGate::arms_ok(const CycleInputs& in, messages::BoundedText* why) const noexcept {
  for (int a = 0; a < num_arms_; ++a) {
    const ipc::ArmState* arm = in.arm[static_cast<std::size_t>(a)];
    const InputStatus st = in.arm_status[static_cast<std::size_t>(a)];
    if (arm == nullptr || st != InputStatus::kFresh) {
      if (why != nullptr)
        set_text(*why, "arm %d state %s", a, to_string(arm == nullptr ? InputStatus::kAbsent : st));
      return false;
    }
    const double age_s = 1e-9 * static_cast<double>(in.now_ns - arm->time_ns);
    if (age_s > limits_.arm_state_timeout_s) {
      if (why != nullptr) {
        set_text(*why, "arm %d state too old (%.1f ms > %.1f ms)", a, ms(age_s),
                 ms(limits_.arm_state_timeout_s));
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

bool SafetyGate::inside_workspace(const Eigen::Vector3d& p, int& axis) const noexcept {
  for (int d = 0; d < 3; ++d) {
    if (p[d] < limits_.workspace_min_m[d] || p[d] > limits_.workspace_max_m[d]) {
      axis = d;
      return false;
    }
  }
  return true;
}

void SafetyGate::check_faults(const CycleInputs& in, ModeMachine& modes, CycleOutputs& out) noexcept {
  const std::uint64_t drops = in.command_drops;
  const bool dropped = drops > last_command_drops_;
  last_command_drops_ = drops;
  if (modes.mode() == Mode::kFault) return;
  if (in.consecutive_overruns > limits_.max_consecutive_overruns) {
    (void)modes.raise(Event::kFault, in.now_ns, out, "persistent overruns: %u in a row > %u",
                      in.consecutive_overruns, limits_.max_consecutive_overruns);
    return;
  }
  messages::BoundedText why;
  if (!is_engaged(modes.mode())) {
    if (!arms_ok(in, nullptr)) out.flags |= flags::kArmNotReady;
    return;
  }
  if (!arms_ok(in, &why)) {
    (void)modes.raise(Event::kFault, in.now_ns, out, "%s: holding", why.chars.data());
    return;
  }
  if (dropped) {
    (void)modes.raise(Event::kFault, in.now_ns, out,
                      "gripper command ring full: %llu command(s) dropped (arm driver not consuming)",
                      static_cast<unsigned long long>(drops));
    return;
  }
  const bool grasp_held = modes.grasp_held();
  for (int a = 0; grasp_held && a < num_arms_; ++a) {
    const ipc::GraspState g = in.arm[static_cast<std::size_t>(a)]->grasp_state;
    if (g != ipc::GraspState::kGrasped) {
      (void)modes.raise(Event::kFault, in.now_ns, out, "grasp lost: arm %d reports %s", a,
                        grasp_state_name(g));
      return;
    }
  }
  for (int a = 0; a < num_arms_; ++a) {
    const Eigen::Vector3d p = to_eigen(in.arm[static_cast<std::size_t>(a)]->gripper_position_m);
    int d = 0;
    if (!inside_workspace(p, d)) {
      (void)modes.raise(Event::kFault, in.now_ns, out,
                        "gripper of arm %d outside the workspace box (axis %d: %.4f m)", a, d, p[d]);
      return;
    }
  }
}

bool SafetyGate::start_allowed(const CycleInputs& in, const Eigen::VectorXd& grasp_points,
                               messages::BoundedText& why) const noexcept {
  if (!arms_ok(in, &why)) return false;
  if (!observation_ok_) {
    set_text(why, "observation %s or too old", to_string(in.observation_status));
    return false;
  }
  for (int a = 0; a < num_arms_; ++a) {
    const Eigen::Vector3d g = grasp_points.segment<3>(3 * a);
    const Eigen::Vector3d p = to_eigen(in.arm[static_cast<std::size_t>(a)]->gripper_position_m);
    for (int d = 0; d < 3; ++d) {
      if (g[d] < limits_.workspace_min_m[d] || g[d] > limits_.workspace_max_m[d]) {
        set_text(why, "grasp point of arm %d outside the workspace box (axis %d: %.4f m)", a, d, g[d]);
        return false;
      }
      if (p[d] < limits_.workspace_min_m[d] || p[d] > limits_.workspace_max_m[d]) {
        set_text(why, "gripper of arm %d outside the workspace box (axis %d: %.4f m)", a, d, p[d]);
        return false;
      }
    }
  }
  return true;
}

bool SafetyGate::hold(const CycleInputs& in, const ComplianceSnapshot& snapshot, bool current,
                      ModeMachine& modes, CycleOutputs& out) noexcept {
  if (modes.changes() != hold_mode_changes_) {
    // A new mode reports its holds afresh.
    holding_observation_ = holding_compliance_ = false;
    hold_mode_changes_ = modes.changes();
  }
  const bool hold_obs = !observation_ok_;
  const double age_s = 1e-9 * static_cast<double>(in.now_ns - snapshot.config_time_ns);
  // A snapshot of the newest configuration the cycle published is current
  // however old: the model has not moved since, so W has nothing to lag
  // behind (a cycle that waited in planned would otherwise hold for ever,
  // since it publishes configurations only when its model moves).
  const bool hold_comp = modes.mode() == Mode::kManipulating && !current && age_s > max_compliance_age_s_;
  if (hold_obs != holding_observation_) {
    if (hold_obs) {
      const double obs_age = in.observation != nullptr
                                 ? 1e-9 * static_cast<double>(in.now_ns - in.observation->capture_time_ns)
                                 : 0.0;
      modes.note(in.now_ns, out, "hold: observation %s (age %.1f ms, limit %.1f ms)",
                 to_string(in.observation_status), ms(obs_age), ms(limits_.observation_timeout_s));
    } else {
      modes.note(in.now_ns, out, "resume: observation fresh");
    }
    holding_observation_ = hold_obs;
  }
  if (hold_comp != holding_compliance_) {
    if (hold_comp) {
      modes.note(in.now_ns, out,
                 "hold: compliance snapshot %.1f ms old (limit %.1f ms): updater not keeping up", ms(age_s),
                 ms(max_compliance_age_s_));
    } else {
      modes.note(in.now_ns, out, "resume: compliance snapshot %.1f ms old", ms(age_s));
    }
    holding_compliance_ = hold_comp;
  }
  if (hold_obs) out.flags |= flags::kHoldObservation;
  if (hold_comp) out.flags |= flags::kHoldCompliance;
  return hold_obs || hold_comp;
}

}  // namespace softgrasp::loop::detail
