#include <gtest/gtest.h>

#include "harness.hpp"
#include "softgrasp/canopen_sim/simulated_gripper.hpp"
#include "softgrasp/core/error.hpp"

namespace softgrasp::canopen_sim {
namespace {

using canopen::DriveState;
using test::Master;
constexpr canopen::NodeId kNode = 7;

class Gripper : public test::BusTest<SimulatedGripper> {
 protected:
  void SetUp() override {
    GripperConfig c;  // 1 µm per count, opening 0.04 m of 0.08 m
    c.drive.heartbeat_ms = 0;
    boot(c);
    m_.write_ok(kNode, 0x6060, 0, 1, 1);  // profile position
    for (const std::uint16_t cw : {0x06, 0x07, 0x0F}) m_.write_ok(kNode, 0x6040, 0, cw, 2);
    ASSERT_EQ(drive_->snapshot().drive, DriveState::kOperationEnabled);
  }

  void move_to(std::int32_t counts) {
    m_.write_ok(kNode, 0x607A, 0, static_cast<std::uint32_t>(counts), 4);
    // Change set immediately (bit 5): a new opening replaces the running move.
    m_.write_ok(kNode, 0x6040, 0, 0x3F, 2);
    m_.write_ok(kNode, 0x6040, 0, 0x2F, 2);
  }
  std::int16_t current() { return static_cast<std::int16_t>(m_.read_value(kNode, 0x6078, 0)); }
  std::int32_t following_error() { return static_cast<std::int32_t>(m_.read_value(kNode, 0x60F4, 0)); }
};

TEST_F(Gripper, ClosingOnAnObjectStopsAtItsWidthWithContactCurrent) {
  drive_->place_object(0.02);
  move_to(0);
  int contact_ms = -1;
  for (int t = 0; t < 2000 && contact_ms < 0; t += 5) {
    m_.run(5);
    if (current() <= -800) contact_ms = t;
  }
  ASSERT_GE(contact_ms, 0);
  EXPECT_NEAR(drive_->opening(), 0.02, 1e-6);
  EXPECT_EQ(m_.read_value(kNode, 0x6064, 0), 20000U);
  // The target is further closed: the following error grows while the jaws stand still.
  const std::int32_t first = following_error();
  m_.run(20);
  const std::int32_t later = following_error();
  EXPECT_LT(first, 0);
  EXPECT_LT(later, first);
  EXPECT_EQ(drive_->snapshot().position, 20000);
  // The master's grasp: hold a squeeze inside the following error window.
  move_to(19000);
  m_.run(1000);
  EXPECT_EQ(drive_->snapshot().drive, DriveState::kOperationEnabled);
  EXPECT_EQ(current(), -800);
  EXPECT_EQ(following_error(), -1000);
  EXPECT_EQ(drive_->snapshot().position, 20000);
  // Left closing on the object, the drive faults on the following error.
  move_to(0);
  m_.run(1500);
  EXPECT_EQ(drive_->snapshot().drive, DriveState::kFault);
  EXPECT_EQ(drive_->snapshot().error_code, 0x8611);
  // The object taken away, the jaws close on nothing.
  drive_->remove_object();
  for (const std::uint16_t cw : {0x80, 0x06, 0x07, 0x0F}) m_.write_ok(kNode, 0x6040, 0, cw, 2);
  move_to(0);
  m_.run(1000);
  EXPECT_EQ(drive_->snapshot().position, 0);
}

TEST_F(Gripper, ClosedOnNothingReachesTheClosedEnd) {
  move_to(0);
  m_.run(1500);
  EXPECT_EQ(drive_->snapshot().position, 0);
  EXPECT_EQ(current(), 0);
  EXPECT_EQ(m_.read_value(kNode, 0x6041, 0), 0x0637U);  // target reached
  // Past the closed end: the jaws press on each other there.
  move_to(-1000);
  m_.run(200);
  EXPECT_EQ(drive_->snapshot().position, 0);
  EXPECT_EQ(current(), -800);
  // And the open end stops an opening.
  move_to(90000);
  m_.run(2500);
  EXPECT_EQ(drive_->snapshot().position, 80000);
}

TEST_F(Gripper, AJamBlocksTheJawsAtAnyOpening) {
  move_to(30000);
  m_.run(1000);
  ASSERT_EQ(drive_->snapshot().position, 30000);
  drive_->set_jammed(true);
  move_to(60000);
  m_.run(100);
  EXPECT_EQ(drive_->snapshot().position, 30000);
  EXPECT_EQ(current(), 800);
  m_.run(1000);
  EXPECT_EQ(drive_->snapshot().drive, DriveState::kFault);
  EXPECT_EQ(drive_->snapshot().position, 30000);
  drive_->set_jammed(false);
  for (const std::uint16_t cw : {0x80, 0x06, 0x07, 0x0F}) m_.write_ok(kNode, 0x6040, 0, cw, 2);
  move_to(60000);
  m_.run(1000);
  EXPECT_EQ(drive_->snapshot().position, 60000);
}

TEST(GripperConfig, AnObjectFromTheConfigAndBadConfigs) {
  Master m;
  GripperConfig c;
  c.object_width = 0.03;
  SimulatedGripper gripper(c);
  m.bus().attach(gripper);
  m.run(1);
  m.write_ok(kNode, 0x6060, 0, 8, 1);
  for (const std::uint16_t cw : {0x06, 0x07, 0x0F}) m.write_ok(kNode, 0x6040, 0, cw, 2);
  m.nmt(canopen::NmtCommand::kStart, kNode);
  m.write_ok(kNode, 0x607A, 0, 0, 4);
  for (int k = 0; k < 300; ++k) {
    m.sync();
    m.run(1);
  }
  EXPECT_NEAR(gripper.opening(), 0.03, 1e-6);
  m.bus().detach(gripper);

  c.object_width = 0.1;
  EXPECT_THROW(SimulatedGripper{c}, core::InputError);
  c.object_width.reset();
  c.max_opening = 0.0;
  EXPECT_THROW(SimulatedGripper{c}, core::InputError);
  DriveConfig d;
  d.node_id = 0;
  EXPECT_THROW(SimulatedDrive{d}, core::InputError);
  d.node_id = 128;
  EXPECT_THROW(SimulatedDrive{d}, core::InputError);
  d.node_id = 1;
  d.max_velocity = 0.0;
  EXPECT_THROW(SimulatedDrive{d}, core::InputError);
  d.max_velocity = 1.0;
  d.device_name = std::string(65, 'x');
  EXPECT_THROW(SimulatedDrive{d}, core::InputError);
}

}  // namespace
}  // namespace softgrasp::canopen_sim
