#include "softgrasp/loop/loop_io.hpp"

namespace softgrasp::loop {

InputStatus classify(const ipc::ReadInfo& info, bool have_value) noexcept {
  switch (info.status) {
    case ipc::Status::kFresh:
    case ipc::Status::kBusy:  // alive, mid-write: the previous value stands (its age is checked)
      return have_value ? InputStatus::kFresh : InputStatus::kAbsent;
    case ipc::Status::kStale:
    case ipc::Status::kTorn:
    case ipc::Status::kEmpty:  // a restarted producer that has not written yet
      return have_value ? InputStatus::kStale : InputStatus::kAbsent;
    case ipc::Status::kAbsent:
    case ipc::Status::kIncompatible:
      return InputStatus::kAbsent;
  }
  return InputStatus::kAbsent;
}

LoopIo::LoopIo(const LoopChannels& channels)
    : ch_(channels),
      command_(std::make_unique<messages::Command>()),
      goal_(std::make_unique<messages::Goal>()),
      plan_(std::make_unique<messages::GraspPlan>()) {}

namespace {

// Copies a slot's value into `buffer` when its sequence moved; returns the
// sequence of what `buffer` holds (0: nothing yet).
template <class T>
std::uint64_t poll_slot(const messages::InProcessSlot<T>* slot, T& buffer, std::uint64_t held) noexcept {
  if (slot == nullptr || slot->sequence() == held) return held;
  std::uint64_t seq = 0;
  if (slot->read(buffer, &seq)) return seq;
  return held;  // a write kept overlapping: try again next tick
}

}  // namespace

void LoopIo::read(std::int64_t now_ns, std::uint32_t consecutive_overruns, CycleInputs& in) noexcept {
  in.now_ns = now_ns;
  in.consecutive_overruns = consecutive_overruns;
  if (ch_.key_points != nullptr) {
    const ipc::ReadInfo info = ch_.key_points->read_if_new();
    have_observation_ = have_observation_ || info.updated;
    in.observation_status = classify(info, have_observation_);
    in.observation = have_observation_ ? &ch_.key_points->value() : nullptr;
  } else {
    in.observation_status = InputStatus::kAbsent;
    in.observation = nullptr;
  }
  in.command_drops = 0;
  for (std::size_t a = 0; a < kMaxArms; ++a) {
    auto* reader = ch_.arm_states[a];
    if (reader != nullptr) {
      const ipc::ReadInfo info = reader->read();
      have_arm_[a] = have_arm_[a] || info.updated;
      in.arm_status[a] = classify(info, have_arm_[a]);
      in.arm[a] = have_arm_[a] ? &reader->value() : nullptr;
    } else {
      in.arm_status[a] = InputStatus::kAbsent;
      in.arm[a] = nullptr;
    }
    if (ch_.gripper_commands[a] != nullptr) in.command_drops += ch_.gripper_commands[a]->dropped();
  }
  command_seq_ = poll_slot(ch_.commands, *command_, command_seq_);
  goal_seq_ = poll_slot(ch_.goals, *goal_, goal_seq_);
  plan_seq_ = poll_slot(ch_.plans, *plan_, plan_seq_);
  in.command = command_seq_ != 0 ? command_.get() : nullptr;
  in.command_sequence = command_seq_;
  in.goal = goal_seq_ != 0 ? goal_.get() : nullptr;
  in.goal_sequence = goal_seq_;
  in.plan = plan_seq_ != 0 ? plan_.get() : nullptr;
  in.plan_sequence = plan_seq_;
}

void LoopIo::write(CycleOutputs& out) noexcept {
  for (std::uint32_t a = 0; a < out.command_count && a < kMaxArms; ++a) {
    auto* ring = ch_.gripper_commands[a];
    if (ring == nullptr) continue;
    out.commands[a].sequence = ++command_sequence_[a];
    if (!ring->push(out.commands[a])) ++counters_.commands_dropped;
  }
  if (ch_.states != nullptr && !ch_.states->try_push(out.state, out.state.time_ns))
    ++counters_.states_dropped;
  for (std::uint32_t t = 0; t < out.transition_count; ++t) {
    if (ch_.transitions != nullptr &&
        !ch_.transitions->try_push(out.transitions[t], out.transitions[t].time_ns)) {
      ++counters_.transitions_dropped;
    }
  }
  if (out.has_reply && ch_.replies != nullptr && !ch_.replies->try_push(out.reply))
    ++counters_.replies_dropped;
}

}  // namespace softgrasp::loop
