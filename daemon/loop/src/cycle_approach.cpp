// ControlCycle: the approach — the gripper to the grasp point at bounded
// speed with open jaws, then close and wait for kGrasped.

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

void ControlCycle::approach_tick_(const CycleInputs& in, CycleOutputs& out) noexcept {
  if (hold_check_(in, out)) return;
  const double speed = std::min(config_.control.approach_speed_m_s, config_.safety.max_gripper_speed_m_s);
  const double max_d = std::min(speed * config_.period_s, step_bound_m_);
  bool arrived = true;
  for (int a = 0; a < num_arms_; ++a) {
    const auto k = static_cast<std::size_t>(a);
    const Eigen::Vector3d d = approach_target_[k] - setpoint_[k];
    const double n = d.norm();
    if (n > max_d) {
      setpoint_[k] += d * (max_d / n);
      arrived = false;
    } else {
      setpoint_[k] = approach_target_[k];
    }
    const Eigen::Vector3d p = to_eigen(in.arm[k]->gripper_position_m);
    if ((p - approach_target_[k]).norm() > config_.approach_tolerance_m) arrived = false;
  }
  arm_command_ = ArmCommand::kMove;
  if (approach_phase_ == ApproachPhase::kMoving) {
    gripper_action_ = ipc::GripperAction::kOpen;
    if (arrived) {
      approach_phase_ = ApproachPhase::kClosing;
      closing_since_ns_ = in.now_ns;
      gripper_action_ = ipc::GripperAction::kClose;
    }
    return;
  }
  gripper_action_ = ipc::GripperAction::kClose;
  bool all_grasped = true;
  for (int a = 0; a < num_arms_; ++a) {
    const ipc::GraspState g = in.arm[static_cast<std::size_t>(a)]->grasp_state;
    if (g == ipc::GraspState::kClosedEmpty) {
      (void)transition_(Event::kFault, in.now_ns, out, "missed grasp: arm %d closed empty at node %u", a,
                        grasp_ids_[static_cast<std::size_t>(a)]);
      arm_command_ = ArmCommand::kHold;
      gripper_action_ = ipc::GripperAction::kKeep;
      return;
    }
    if (g != ipc::GraspState::kGrasped) all_grasped = false;
  }
  if (all_grasped) {
    (void)transition_(Event::kGrasped, in.now_ns, out, "grasp confirmed at node %u%s", grasp_ids_[0],
                      num_arms_ > 1 ? " (and the others)" : "");
    for (int a = 0; a < num_arms_; ++a)
      grasp_at_close_[static_cast<std::size_t>(a)] = setpoint_[static_cast<std::size_t>(a)];
    grasp_.close_grasp();
    best_rms_ = window_start_best_ =
        measured_rms_ >= 0.0 ? measured_rms_ : std::numeric_limits<double>::infinity();
    window_elapsed_s_ = 0.0;
    arm_command_ = ArmCommand::kHold;
    gripper_action_ = ipc::GripperAction::kKeep;
    return;
  }
  if (1e-9 * static_cast<double>(in.now_ns - closing_since_ns_) > config_.grasp_timeout_s) {
    (void)transition_(Event::kFault, in.now_ns, out, "grasp not confirmed within %.1f s of closing",
                      config_.grasp_timeout_s);
    arm_command_ = ArmCommand::kHold;
    gripper_action_ = ipc::GripperAction::kKeep;
  }
}

}  // namespace softgrasp::loop
