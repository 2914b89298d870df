#pragma once
// What one control tick reads and writes, as plain aggregates. The cycle
// (ControlCycle::step) only ever sees these: no clock, no channel, no queue,
// so a test drives it with a fake clock by filling CycleInputs by hand.
// LoopIo (loop_io.hpp) fills them from the shm channels and the daemon's
// in-process slots, and delivers CycleOutputs.
//
// Pointers in CycleInputs are non-owning and valid for the duration of
// step() only; nullptr means "nothing" (no value ever received / nothing new).

#include <array>
#include <cstdint>

#include "softgrasp/ipc/payloads.hpp"
#include "softgrasp/messages/samples.hpp"

namespace softgrasp::loop {

using messages::kMaxArms;

/// How an input channel looked at this tick (from ipc::ReadInfo).
enum class InputStatus : std::uint8_t {
  kFresh,   ///< producer alive and a value is available
  kStale,   ///< producer not alive (heartbeat old, closed, torn); the last value may be shown
  kAbsent,  ///< no value at all (no segment, never written, incompatible layout)
};

[[nodiscard]] const char* to_string(InputStatus status) noexcept;

struct CycleInputs {
  /// Loop time of this tick, CLOCK_MONOTONIC (or a fake clock) [ns].
  std::int64_t now_ns = 0;

  /// Latest key-point observation (nullptr: none yet) and its channel status.
  const ipc::KeyPointObservation* observation = nullptr;
  InputStatus observation_status = InputStatus::kAbsent;

  /// Latest arm state per arm (nullptr: none yet) and channel status.
  std::array<const ipc::ArmState*, kMaxArms> arm{};
  std::array<InputStatus, kMaxArms> arm_status{InputStatus::kAbsent, InputStatus::kAbsent};

  /// Operator command / goal and a grasp plan from the planner thread, each
  /// with the sequence of the slot it came from; the cycle acts on one when
  /// its sequence differs from the last it saw (0: never written).
  const messages::Command* command = nullptr;
  std::uint64_t command_sequence = 0;
  const messages::Goal* goal = nullptr;
  std::uint64_t goal_sequence = 0;
  const messages::GraspPlan* plan = nullptr;
  std::uint64_t plan_sequence = 0;

  /// From the runner (the daemon's periodic timer): overruns in a row up to
  /// this tick (0 if the previous tick was on time).
  std::uint32_t consecutive_overruns = 0;
  /// Gripper commands refused by a full command ring so far (all arms):
  /// the arm driver is not consuming.
  std::uint64_t command_drops = 0;
};

/// CycleOutputs::flags: what limited or held the motion this tick. A limit
/// that changed a command is never silent: it shows here (and the counters
/// in ControlCycle::counters()).
namespace flags {
inline constexpr std::uint32_t kStepLimited = 1u << 0;  ///< per-tick step / speed bound scaled the step
inline constexpr std::uint32_t kDisplacementLimited = 1u << 1;  ///< max displacement from the grasp point
inline constexpr std::uint32_t kWorkspaceLimited = 1u << 2;     ///< workspace box bound active in the QP
inline constexpr std::uint32_t kForceLimited = 1u << 3;       ///< predicted grasp force bound scaled the step
inline constexpr std::uint32_t kHoldObservation = 1u << 4;    ///< holding: observation stale/absent/old
inline constexpr std::uint32_t kHoldCompliance = 1u << 5;     ///< holding: compliance snapshot too old
inline constexpr std::uint32_t kComplianceSwapped = 1u << 6;  ///< a newer snapshot was taken this tick
inline constexpr std::uint32_t kComplianceUpdated = 1u << 7;  ///< synchronous update ran this tick
inline constexpr std::uint32_t kPlanRequested = 1u << 8;      ///< the planner thread should plan the goal
inline constexpr std::uint32_t kNewFrame = 1u << 9;           ///< a new camera frame was used
inline constexpr std::uint32_t kArmNotReady = 1u << 10;  ///< (idle/planned) an arm is stale/absent/faulted
}  // namespace flags

inline constexpr std::uint32_t kMaxTransitionsPerTick = 4;

struct CycleOutputs {
  /// One command per arm, every tick (hold, move or quick-stop): the arm
  /// driver's command watchdog sees the loop alive.
  std::uint32_t command_count = 0;
  std::array<ipc::GripperCommand, kMaxArms> commands{};

  /// The per-tick state sample.
  messages::TissueState state;

  /// Mode changes this tick, in order, each with its reason. A hold entered
  /// or left without a mode change (stale observation) is published as a
  /// transition from a mode to itself, so it carries its reason too.
  std::uint32_t transition_count = 0;
  std::array<messages::ModeTransition, kMaxTransitionsPerTick> transitions{};

  /// Reply to the command seen this tick, if any.
  bool has_reply = false;
  messages::CommandReply reply;

  std::uint32_t flags = 0;  ///< flags::k*
};

}  // namespace softgrasp::loop
