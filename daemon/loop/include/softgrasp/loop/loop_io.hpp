#pragma once
// LoopIo: the thin adapter between ControlCycle and the world. read() polls
// the shm channels (key points, arm states) and the daemon's in-process
// slots (command, goal, plan) into CycleInputs; write() pushes the gripper
// commands into the command ring(s) and the samples into the lock-free
// queues the DDS publisher thread drains. Never blocks, throws or allocates
// (the goal/plan/command copies live in buffers allocated at construction).
//
//   LoopIo io(channels);
//   each tick:  io.read(now_ns, overruns, in);  cycle.step(in, out);  io.write(out);
//
// The queue types are messages/sample_queues.hpp's, which the DDS bridge (the
// consumer) uses too.

#include <array>
#include <cstdint>
#include <memory>

#include "softgrasp/ipc/latest_value_channel.hpp"
#include "softgrasp/ipc/ring_channel.hpp"
#include "softgrasp/loop/cycle_io.hpp"
#include "softgrasp/messages/in_process_queue.hpp"
#include "softgrasp/messages/sample_queues.hpp"
#include "softgrasp/messages/samples.hpp"

namespace softgrasp::loop {

using messages::ReplyQueue;
using messages::TissueStateQueue;
using messages::TransitionQueue;

/// Non-owning endpoints; each may be null (then that input is absent /
/// that output is not delivered), except as noted.
struct LoopChannels {
  ipc::LatestValueReader<ipc::KeyPointObservation>* key_points = nullptr;
  std::array<ipc::LatestValueReader<ipc::ArmState>*, kMaxArms> arm_states{};
  std::array<ipc::RingWriter<ipc::GripperCommand>*, kMaxArms> gripper_commands{};
  messages::InProcessSlot<messages::Command>* commands = nullptr;
  messages::InProcessSlot<messages::Goal>* goals = nullptr;
  messages::InProcessSlot<messages::GraspPlan>* plans = nullptr;
  TissueStateQueue* states = nullptr;
  TransitionQueue* transitions = nullptr;
  ReplyQueue* replies = nullptr;
};

/// What write() could not deliver (queues full: the consumer is behind).
struct LoopIoCounters {
  std::uint64_t commands_dropped = 0;  ///< ring full (the cycle faults on it via CycleInputs::command_drops)
  std::uint64_t states_dropped = 0;
  std::uint64_t transitions_dropped = 0;
  std::uint64_t replies_dropped = 0;
};

/// ipc::ReadInfo → the cycle's view; `have_value`: a value was ever delivered.
[[nodiscard]] InputStatus classify(const ipc::ReadInfo& info, bool have_value) noexcept;

class LoopIo {
 public:
  explicit LoopIo(const LoopChannels& channels);
  LoopIo(const LoopIo&) = delete;
  LoopIo& operator=(const LoopIo&) = delete;

  void read(std::int64_t now_ns, std::uint32_t consecutive_overruns, CycleInputs& in) noexcept;
  /// Pushes the commands, states, transitions and the reply. Each command
  /// is first stamped with its ring's next sequence (GripperCommand::sequence:
  /// strictly increasing from 1 for the life of the ring, so across the
  /// cycles the planning thread swaps in, which count from 1 each), and
  /// `out` keeps the stamped value.
  void write(CycleOutputs& out) noexcept;

  [[nodiscard]] const LoopIoCounters& counters() const noexcept { return counters_; }

 private:
  LoopChannels ch_;
  bool have_observation_ = false;
  std::array<bool, kMaxArms> have_arm_{};
  std::unique_ptr<messages::Command> command_;
  std::unique_ptr<messages::Goal> goal_;
  std::unique_ptr<messages::GraspPlan> plan_;
  std::uint64_t command_seq_ = 0, goal_seq_ = 0, plan_seq_ = 0;
  LoopIoCounters counters_;
  std::array<std::uint64_t, kMaxArms> command_sequence_{};
};

}  // namespace softgrasp::loop
