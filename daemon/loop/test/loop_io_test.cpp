// LoopIo against real shm channels (in-process producer/consumer): channel
// statuses reach the cycle as fresh / stale / absent, commands land in the
// ring, samples in the queues, slots are delivered by sequence, and read()
// / write() allocate nothing.

#include "softgrasp/loop/loop_io.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <string>

#include "softgrasp/ipc/segment_name.hpp"
#include "softgrasp/test_support/alloc_counter.hpp"

namespace softgrasp::loop {
namespace {

std::int64_t g_now_ns = 1'000'000'000;
std::int64_t fake_now() noexcept { return g_now_ns; }

std::string cell_name() { return "looptest" + std::to_string(::getpid()); }

TEST(LoopIo, ClassifyMapsEveryReadStatus) {
  ipc::ReadInfo i;
  i.status = ipc::Status::kFresh;
  EXPECT_EQ(classify(i, true), InputStatus::kFresh);
  EXPECT_EQ(classify(i, false), InputStatus::kAbsent);
  i.status = ipc::Status::kBusy;
  EXPECT_EQ(classify(i, true), InputStatus::kFresh);
  for (const ipc::Status s : {ipc::Status::kStale, ipc::Status::kTorn, ipc::Status::kEmpty}) {
    i.status = s;
    EXPECT_EQ(classify(i, true), InputStatus::kStale);
    EXPECT_EQ(classify(i, false), InputStatus::kAbsent);
  }
  for (const ipc::Status s : {ipc::Status::kAbsent, ipc::Status::kIncompatible}) {
    i.status = s;
    EXPECT_EQ(classify(i, true), InputStatus::kAbsent);
  }
}

TEST(LoopIo, ReadsChannelsAndSlotsWritesRingAndQueues) {
  const std::string cell = cell_name();
  ipc::WriterOptions kw(ipc::segment_name(cell, "keypoints"));
  kw.clock = &fake_now;
  kw.unlink_on_close = true;
  ipc::WriterOptions aw(ipc::segment_name(cell, "arm_state"));
  aw.clock = &fake_now;
  aw.unlink_on_close = true;
  ipc::WriterOptions cw(ipc::segment_name(cell, "gripper_command"));
  cw.clock = &fake_now;
  cw.unlink_on_close = true;
  cw.ring_capacity = 4;
  ipc::ReaderOptions kr(ipc::segment_name(cell, "keypoints"));
  kr.clock = &fake_now;
  kr.stale_after_ns = 50'000'000;
  kr.reattach_interval_ns = 0;  // pick the producers up at once (fake clock)
  ipc::ReaderOptions ar(ipc::segment_name(cell, "arm_state"));
  ar.clock = &fake_now;
  ar.stale_after_ns = 5'000'000;
  ar.reattach_interval_ns = 0;

  // Readers first: nothing there yet.
  ipc::LatestValueReader<ipc::KeyPointObservation> key_points(kr);
  ipc::LatestValueReader<ipc::ArmState> arm(ar);
  ipc::RingWriter<ipc::GripperCommand> commands(cw);
  messages::InProcessSlot<messages::Command> command_slot;
  messages::InProcessSlot<messages::Goal> goal_slot;
  messages::InProcessSlot<messages::GraspPlan> plan_slot;
  TissueStateQueue states;
  TransitionQueue transitions;
  ReplyQueue replies;
  LoopChannels ch;
  ch.key_points = &key_points;
  ch.arm_states[0] = &arm;
  ch.gripper_commands[0] = &commands;
  ch.commands = &command_slot;
  ch.goals = &goal_slot;
  ch.plans = &plan_slot;
  ch.states = &states;
  ch.transitions = &transitions;
  ch.replies = &replies;
  LoopIo io(ch);
  CycleInputs in;
  io.read(g_now_ns, 0, in);
  EXPECT_EQ(in.observation_status, InputStatus::kAbsent);
  EXPECT_EQ(in.observation, nullptr);
  EXPECT_EQ(in.arm_status[0], InputStatus::kAbsent);
  EXPECT_EQ(in.command, nullptr);

  ipc::LatestValueWriter<ipc::KeyPointObservation> camera(kw);
  ipc::LatestValueWriter<ipc::ArmState> arm_driver(aw);
  ipc::KeyPointObservation obs{};
  obs.frame_id = 7;
  obs.count = 1;
  camera.write(obs);
  ipc::ArmState state{};
  state.time_ns = g_now_ns;
  arm_driver.write(state);
  messages::Command cmd{};
  cmd.request_id = 5;
  cmd.kind = messages::CommandKind::kStart;
  command_slot.write(cmd);

  CycleOutputs out{};
  out.command_count = 1;
  out.transition_count = 1;
  out.has_reply = true;
  {
    softgrasp::test_support::AllocationCounter counter;
    for (int k = 0; k < 10; ++k) {
      g_now_ns += 1'000'000;
      io.read(g_now_ns, 2, in);
      io.write(out);
    }
    EXPECT_EQ(counter.allocations(), 0u);
  }
  EXPECT_EQ(in.observation_status, InputStatus::kFresh);
  ASSERT_NE(in.observation, nullptr);
  EXPECT_EQ(in.observation->frame_id, 7u);
  EXPECT_EQ(in.consecutive_overruns, 2u);
  ASSERT_NE(in.command, nullptr);
  EXPECT_EQ(in.command->request_id, 5u);
  EXPECT_NE(in.command_sequence, 0u);
  EXPECT_EQ(in.goal, nullptr);
  // The arm (5 ms timeout) went stale while the camera (50 ms) did not.
  EXPECT_EQ(in.arm_status[0], InputStatus::kStale);
  ASSERT_NE(in.arm[0], nullptr);
  // The ring holds 4: the other 6 were refused, counted, and reported.
  EXPECT_EQ(io.counters().commands_dropped, 6u);
  io.read(g_now_ns, 0, in);
  EXPECT_EQ(in.command_drops, 6u);
  messages::TissueState s;
  int popped = 0;
  while (states.try_pop(s)) ++popped;
  EXPECT_EQ(popped, 10);
  messages::ModeTransition t;
  EXPECT_TRUE(transitions.try_pop(t));
  messages::CommandReply r;
  EXPECT_TRUE(replies.try_pop(r));
}

}  // namespace
}  // namespace softgrasp::loop

namespace softgrasp::loop {
namespace {

// The ring's sequence is LoopIo's, not the cycle's: softgraspd swaps in a
// new ControlCycle with each plan, and a driver ignores any sequence it has
// already applied in the ring's generation (GripperCommand::sequence).
TEST(LoopIo, CommandSequencesIncreaseAcrossCycles) {
  const std::string cell = cell_name() + "seq";
  ipc::WriterOptions cw(ipc::segment_name(cell, "gripper_command"));
  cw.clock = &fake_now;
  cw.unlink_on_close = true;
  ipc::RingWriter<ipc::GripperCommand> commands(cw);
  ipc::ReaderOptions cr(ipc::segment_name(cell, "gripper_command"));
  cr.clock = &fake_now;
  cr.reattach_interval_ns = 0;
  ipc::RingReader<ipc::GripperCommand> driver(cr);
  ipc::GripperCommand c;
  (void)driver.pop(c);  // attach (the backlog before attaching is dropped)
  LoopChannels ch;
  ch.gripper_commands[0] = &commands;
  LoopIo io(ch);
  for (int cycle = 0; cycle < 3; ++cycle) {
    CycleOutputs out{};  // each cycle's own numbering starts again
    out.command_count = 1;
    out.commands[0].sequence = 1;
    io.write(out);
    EXPECT_EQ(out.commands[0].sequence, static_cast<std::uint64_t>(cycle + 1));
  }
  for (std::uint64_t expected = 1; expected <= 3; ++expected) {
    ASSERT_TRUE(driver.pop(c).updated);
    EXPECT_EQ(c.sequence, expected);
  }
}

}  // namespace
}  // namespace softgrasp::loop
