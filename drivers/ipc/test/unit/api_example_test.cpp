// The usage shown in docs/ipc.md, compiled and run: a driver writes arm
// state, the daemon reads it each tick and sends commands through a ring.
#include <gtest/gtest.h>
#include <unistd.h>

#include <string>

#include "softgrasp/ipc/latest_value_channel.hpp"
#include "softgrasp/ipc/payloads.hpp"
#include "softgrasp/ipc/ring_channel.hpp"
#include "softgrasp/ipc/segment_name.hpp"

namespace softgrasp::ipc {
namespace {

TEST(ApiExample, ArmStateAndGripperCommandRoundTrip) {
  const std::string cell = "example" + std::to_string(getpid());
  const std::string state_name = segment_name(cell, ArmState::kDefaultChannel);
  const std::string command_name = segment_name(cell, GripperCommand::kDefaultChannel);

  // Arm driver: publishes its state.
  WriterOptions w(state_name);
  w.unlink_on_close = true;
  LatestValueWriter<ArmState> state_out(w);

  // Daemon: reads the state each tick, sends commands.
  ReaderOptions r(state_name);
  r.stale_after_ns = 10'000'000;
  LatestValueReader<ArmState> state_in(r);
  WriterOptions c(command_name);
  c.ring_capacity = 64;
  c.unlink_on_close = true;
  RingWriter<GripperCommand> command_out(c);

  // Arm driver: consumes commands.
  RingReader<GripperCommand> command_in{ReaderOptions(command_name)};

  ArmState s{};
  s.driver_state = DriverState::kReady;
  s.gripper_position_m = {0.1, 0.2, 0.3};
  state_out.write(s);

  const ReadInfo info = state_in.read();
  ASSERT_EQ(info.status, Status::kFresh);
  const ArmState& arm = state_in.value();
  EXPECT_EQ(arm.driver_state, DriverState::kReady);
  EXPECT_EQ(arm.gripper_position_m.z, 0.3);

  GripperCommand cmd{};
  cmd.sequence = 1;
  cmd.mode = CommandMode::kMove;
  cmd.reference = PoseReference::kIncrement;
  cmd.position_m = {0.0, 0.0, -0.001};
  ASSERT_TRUE(command_out.push(cmd));

  GripperCommand m{};
  int applied = 0;
  while (command_in.pop(m).updated) {
    EXPECT_EQ(m.sequence, 1u);
    EXPECT_EQ(m.mode, CommandMode::kMove);
    ++applied;
  }
  EXPECT_EQ(applied, 1);
}

}  // namespace
}  // namespace softgrasp::ipc
