#pragma once
// What the driver does with the daemon's commands, before any kinematics:
// which command is fresh, which is a repeat, where a move goes, and when the
// daemon has gone quiet. Its own small class, as ros2_control keeps its
// joint limits apart from the controller; the driver cycle calls it.
//
// Rules (docs/arm.md, "Commands"):
//  - a command whose sequence is not above the last applied one of the same
//    ring generation is a repeat (a restarted driver may see the last one
//    twice) and is ignored; a new generation (a restarted daemon) starts
//    the count again;
//  - a command older than the timeout when it is read (time_ns) is stale
//    and ignored: it says nothing about the daemon now;
//  - a move's target (absolute, or the increment composed with the current
//    target: position added, rotation pre-multiplied in the cell frame) must
//    be finite with a unit quaternion (|q| within 1e-6 after the daemon's
//    rounding) and its tool centre point inside the workspace box; otherwise
//    it is refused with ArmFault::kCommandRejected (+ kWorkspaceLimit),
//    never clipped;
//  - after a first command, no fresh command for command_timeout_s is a
//    timeout: the driver quick-stops (ArmFault::kCommandTimeout) until the
//    next hold or move.
// No allocation, no exceptions: called from the driver's cycle.

#include <Eigen/Geometry>
#include <cstdint>

#include "softgrasp/arm/arm_config.hpp"
#include "softgrasp/ipc/payloads.hpp"

namespace softgrasp::arm {

enum class GateVerdict : std::uint8_t {
  kMove,       ///< go to `target`
  kHold,       ///< stay where the arm is
  kQuickStop,  ///< stop now
  kRepeat,     ///< already applied: nothing to do
  kStale,      ///< older than the timeout: ignored
  kRejected,   ///< invalid or outside the workspace: see fault_bits
};

struct GateDecision {
  GateVerdict verdict = GateVerdict::kRepeat;
  /// kMove: the tool centre point's target pose, cell frame.
  Eigen::Isometry3d target = Eigen::Isometry3d::Identity();
  ipc::GripperAction gripper = ipc::GripperAction::kKeep;
  /// kRejected: why (ipc::ArmFault bits).
  std::uint32_t fault_bits = 0;
};

class CommandGate {
 public:
  explicit CommandGate(const ArmConfig& config) noexcept;

  /// One command read from the ring (in ring order), with the ring's
  /// generation. `current_target`: where the arm is going now (an
  /// increment is composed with it).
  [[nodiscard]] GateDecision accept(const ipc::GripperCommand& command, std::uint64_t generation,
                                    const Eigen::Isometry3d& current_target, std::int64_t now_ns) noexcept;

  /// True once a command has been accepted and none for the timeout since.
  [[nodiscard]] bool timed_out(std::int64_t now_ns) const noexcept;

  /// Sequence of the last command applied (0: none in this generation).
  [[nodiscard]] std::uint64_t last_sequence() const noexcept { return last_sequence_; }

 private:
  Eigen::Vector3d workspace_min_;
  Eigen::Vector3d workspace_max_;
  std::int64_t timeout_ns_;
  std::uint64_t generation_ = 0;
  std::uint64_t last_sequence_ = 0;
  std::int64_t last_fresh_ns_ = 0;
  bool seen_any_ = false;
};

}  // namespace softgrasp::arm
