#pragma once
// One SYNC period of softgrasp-arm, as a pure function (docs/arm.md, "The
// cycle"): the frames received and the commands read since the last period
// in, the frames to send and the ArmState out. The transport and the shm
// channels are outside it (as ros2_control's read / update / write), so
// tests drive it with a manual clock on the virtual bus.
//
// Each step:
//   1. the CANopen master takes the received frames (TPDOs, EMCY, heartbeats);
//   2. node and drive events, the bus state and the gripper become faults;
//   3. each command goes through the CommandGate (repeats, stale commands,
//      the workspace); the newest move is solved by IK from the last joint
//      target (a target outside the joint limits is refused, never clipped);
//   4. the command timeout quick-stops the arm;
//   5. the joint motion limiter moves each joint's set-point towards its
//      target within its speed and acceleration limits; the gripper logic
//      ramps the jaws;
//   6. the master writes every drive's RPDO (controlword + target) and SYNC;
//   7. forward kinematics of the measured joints gives ArmState's pose.
//
// States (ipc::DriverState): kInitialising until every drive shows
// Operation enabled (the set-points then start at the measured positions:
// no jump); kReady until the first command; kMoving / kHolding; kQuickStopped
// after a quick stop or a command timeout, until a hold or move (the drives
// are enabled again and the set-points restart where the arm stopped);
// kFault after a drive fault, an EMCY, a lost or reset node, bus-off, a
// following error or a jammed gripper: the other drives quick-stop, moves
// are refused, and a hold command asks the drives for a fault reset (back
// to kHolding when every drive follows again).
//
// Real-time contract: the constructor allocates (the solver, the master);
// step() does not allocate, throw or block.

#include <array>
#include <cstdint>
#include <span>
#include <string_view>

#include "softgrasp/arm/arm_config.hpp"
#include "softgrasp/arm/command_gate.hpp"
#include "softgrasp/arm/gripper_logic.hpp"
#include "softgrasp/can/can_channel.hpp"
#include "softgrasp/can/can_frame.hpp"
#include "softgrasp/canopen/master.hpp"
#include "softgrasp/canopen/units.hpp"
#include "softgrasp/ipc/payloads.hpp"
#include "softgrasp/kinematics/arm_model.hpp"
#include "softgrasp/kinematics/ik_solver.hpp"
#include "softgrasp/kinematics/joint_motion_limiter.hpp"

namespace softgrasp::arm {

struct CycleInputs {
  std::int64_t now_ns = 0;                        ///< CLOCK_MONOTONIC of this SYNC [ns]
  std::span<const can::CanFrame> frames;          ///< received since the last step, in order
  std::span<const ipc::GripperCommand> commands;  ///< read from the ring since the last step, in order
  std::uint64_t command_generation = 0;           ///< the ring's generation (a restarted daemon: a new one)
  can::BusState bus_state = can::BusState::kErrorActive;
};

struct CycleOutputs {
  std::span<const can::CanFrame> frames;  ///< to send, in order (RPDOs, then SYNC); valid until the next step
  ipc::ArmState state;
  /// Why the driver is in its state (a fault's reason, "quick stop: no command for 0.2 s", ...); valid until
  /// the next step.
  std::string_view reason;
  bool state_changed = false;  ///< driver state or reason differ from the last step's
};

class ArmCycle {
 public:
  /// Node order on the master: joints 0..5, then the gripper.
  static constexpr std::size_t kGripperIndex = kJointCount;

  ArmCycle(const ArmConfig& config, std::int64_t now_ns);

  void step(const CycleInputs& in, CycleOutputs& out) noexcept;

  /// SIGTERM: quick stop, then disable every drive (shutdown_complete()).
  void begin_shutdown() noexcept;
  [[nodiscard]] bool shutdown_complete() const noexcept { return shutdown_done_; }

  [[nodiscard]] ipc::DriverState driver_state() const noexcept { return state_; }
  [[nodiscard]] const canopen::Master& master() const noexcept { return master_; }
  [[nodiscard]] const kinematics::JointVector& joint_setpoints() const noexcept {
    return setpoint_.position_rad;
  }

 private:
  enum class Phase : std::uint8_t {
    kEnabling,
    kRunning,
    kQuickStopping,
    kResetting,
    kStoppingForShutdown,
    kDisabling
  };

  void read_events(std::int64_t now_ns) noexcept;
  void fault(std::uint32_t bits, std::int64_t now_ns, const char* format, ...) noexcept
      __attribute__((format(printf, 4, 5)));
  void apply_commands(const CycleInputs& in) noexcept;
  void start_running(std::int64_t now_ns) noexcept;
  void measure() noexcept;
  void set_reason(const char* format, ...) noexcept __attribute__((format(printf, 2, 3)));

  ArmConfig config_;
  kinematics::ArmModel model_;
  kinematics::IkSolver ik_;
  kinematics::JointMotionLimiter limiter_;
  canopen::Master master_;
  std::array<canopen::PositionScale, kJointCount> scales_;
  CommandGate gate_;
  GripperLogic gripper_;
  double dt_s_;

  Phase phase_ = Phase::kEnabling;
  ipc::DriverState state_ = ipc::DriverState::kInitialising;
  std::uint32_t fault_bits_ = 0;
  kinematics::JointVector measured_rad_ = kinematics::JointVector::Zero();
  double measured_opening_m_ = 0.0;
  kinematics::JointSetpoint setpoint_{};
  kinematics::JointVector joint_target_ = kinematics::JointVector::Zero();
  Eigen::Isometry3d target_pose_ = Eigen::Isometry3d::Identity();
  double gripper_target_m_ = 0.0;
  std::array<std::int32_t, kJointCount + 1> targets_{};
  std::int64_t phase_since_ns_ = 0;
  bool shutdown_done_ = false;

  std::array<char, 192> reason_{};
  std::array<char, 192> last_reason_{};
  ipc::DriverState last_state_ = ipc::DriverState::kInitialising;
};

}  // namespace softgrasp::arm
