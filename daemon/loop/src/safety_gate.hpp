#pragma once
// SafetyGate: the cycle's limits apart from the controller (ros2_control
// joint_limits style). It judges the inputs each tick — observation and arm
// freshness, arm faults, overruns, the command ring, the grasp held, the
// gripper inside the workspace box — and raises the fault or the hold; the
// motion limits of the step itself are the control law's (libcontrol).
// docs/loop.md, "Safety", lists each check with its test. Allocation-free,
// noexcept after construction.

#include <Eigen/Core>
#include <cstdint>
#include <span>

#include "softgrasp/config/cell_config.hpp"
#include "softgrasp/loop/compliance_snapshot.hpp"
#include "softgrasp/loop/cycle_io.hpp"
#include "softgrasp/loop/mode_machine.hpp"
#include "softgrasp/messages/samples.hpp"

namespace softgrasp::loop::detail {

class SafetyGate {
 public:
  SafetyGate(const config::SafetyLimits& limits, double max_compliance_age_s, int num_arms) noexcept;

  /// First thing each tick: is the observation fresh, present and young
  /// enough (observation_ok())?
  void read(const CycleInputs& in) noexcept;
  [[nodiscard]] bool observation_ok() const noexcept { return observation_ok_; }

  /// Every arm fresh, young enough and fault-free; else false with the
  /// reason in `why` (if given).
  [[nodiscard]] bool arms_ok(const CycleInputs& in, messages::BoundedText* why) const noexcept;

  /// The per-tick faults: overruns (every mode but fault), then in engaged
  /// modes arms, command ring, grasp held, gripper in the workspace box;
  /// idle/planned only flag flags::kArmNotReady. Raises Event::kFault.
  void check_faults(const CycleInputs& in, ModeMachine& modes, CycleOutputs& out) noexcept;

  /// Whether `start` may begin the approach: arms and observation ok, every
  /// grasp point (cell frame, 3 per arm) and gripper inside the workspace box.
  [[nodiscard]] bool start_allowed(const CycleInputs& in, const Eigen::VectorXd& grasp_points,
                                   messages::BoundedText& why) const noexcept;

  /// The holds while engaged: observation not ok; compliance snapshot older
  /// than the limit while manipulating unless it is `current` (of the newest
  /// configuration published). Notes a hold entered or left once, sets
  /// flags::kHold*; true: hold this tick.
  bool hold(const CycleInputs& in, const ComplianceSnapshot& snapshot, bool current, ModeMachine& modes,
            CycleOutputs& out) noexcept;

 private:
  [[nodiscard]] bool inside_workspace(const Eigen::Vector3d& p, int& axis) const noexcept;

  config::SafetyLimits limits_;
  double max_compliance_age_s_;
  int num_arms_;
  bool observation_ok_ = false;
  std::uint64_t last_command_drops_ = 0;
  bool holding_observation_ = false, holding_compliance_ = false;
  std::uint64_t hold_mode_changes_ = 0;  // ModeMachine::changes() the hold flags belong to
};

}  // namespace softgrasp::loop::detail
