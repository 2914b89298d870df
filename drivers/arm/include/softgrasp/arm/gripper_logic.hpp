#pragma once
// The gripper's side of the cycle: from the daemon's open/close request and
// the jaw drive's measured opening, the jaw target for this SYNC and the
// grasp state the daemon sees (docs/arm.md, "The gripper").
//
//  - kClose ramps the target towards the closed end at gripper.speed_m_s.
//    Jaws that stop short of it while the drive still lags its target by
//    more than blocked_following_error_m (and have stopped) are on
//    something: kGrasped, and
//    the target stops there (the squeeze is that following error, not an
//    ever-growing one). Jaws within grasp_detection_m of the closed end
//    closed on nothing: kClosedEmpty.
//  - kOpen ramps to open_m: kOpening, then kOpen.
//  - Jaws that do not move (less than grasp_detection_m) for jam_timeout_s
//    after a close or open began are jammed: ArmFault::kGripperJam.
// Pure: no clock, no I/O, no allocation; the cycle feeds it time.

#include <cstdint>

#include "softgrasp/arm/arm_config.hpp"
#include "softgrasp/ipc/payloads.hpp"

namespace softgrasp::arm {

struct GripperStep {
  double target_m = 0.0;  ///< jaw opening to command this cycle [m]
  ipc::GraspState grasp_state = ipc::GraspState::kUnknown;
  bool jammed = false;
};

class GripperLogic {
 public:
  explicit GripperLogic(const GripperSettings& settings) noexcept;

  /// Starts from the measured opening (at enable: no jump).
  void reset(double opening_m) noexcept;
  /// A request from a command (kKeep changes nothing).
  void request(ipc::GripperAction action, std::int64_t now_ns) noexcept;
  /// One cycle: the drive's measured opening [m]; `dt_s` the SYNC period.
  [[nodiscard]] GripperStep step(double measured_m, double dt_s, std::int64_t now_ns) noexcept;

  [[nodiscard]] ipc::GraspState state() const noexcept { return state_; }

 private:
  GripperSettings s_;
  ipc::GraspState state_ = ipc::GraspState::kUnknown;
  double target_m_ = 0.0;
  double start_m_ = 0.0;         // opening when the request began
  double previous_m_ = 0.0;      // measured opening of the last cycle
  double goal_m_ = -1.0;         // open_m or closed_m as requested; < 0: none yet
  std::int64_t started_ns_ = 0;  // when it began
  bool moved_ = false;           // left start_m_ by more than grasp_detection_m
  bool jammed_ = false;
};

}  // namespace softgrasp::arm
