#include <gtest/gtest.h>

#include "harness.hpp"
#include "softgrasp/canopen_sim/simulated_drive.hpp"

namespace softgrasp::canopen_sim {
namespace {

using canopen::DriveState;
using test::bytes;
using test::Master;
using Bytes = std::vector<std::uint8_t>;
constexpr canopen::NodeId kNode = 4;

// Statuswords as the drive shows them (voltage enabled and remote always set).
constexpr std::uint16_t kSwitchOnDisabled = 0x0250;
constexpr std::uint16_t kReadyToSwitchOn = 0x0231;
constexpr std::uint16_t kSwitchedOn = 0x0233;
constexpr std::uint16_t kOperationEnabled = 0x0237;  // no mode selected: no mode bits
constexpr std::uint16_t kQuickStopAtRest = 0x0617;   // + target reached
constexpr std::uint16_t kFault = 0x0218;

class Cia402 : public test::BusTest<> {
 protected:
  void SetUp() override {
    DriveConfig c;
    c.node_id = kNode;
    c.heartbeat_ms = 0;
    boot(c);
  }

  /// Writes the controlword by SDO (acts at once) and returns the statusword read back by SDO.
  std::uint16_t command(std::uint16_t controlword) {
    m_.write_ok(kNode, 0x6040, 0, controlword, 2);
    return static_cast<std::uint16_t>(m_.read_value(kNode, 0x6041, 0));
  }
  DriveState state() const { return drive_->snapshot().drive; }
  void to_operation_enabled() {
    command(0x06);
    command(0x07);
    ASSERT_EQ(command(0x0F) & 0x6F, kOperationEnabled & 0x6F);
  }
};

TEST_F(Cia402, Transitions0And1EndInSwitchOnDisabled) {
  EXPECT_EQ(m_.read_value(kNode, 0x6041, 0), kSwitchOnDisabled);
  // Switch on / enable without shutdown first: no transition.
  EXPECT_EQ(command(0x07), kSwitchOnDisabled);
  EXPECT_EQ(command(0x0F), kSwitchOnDisabled);
}

TEST_F(Cia402, TheEnableAndDisableTransitions) {
  EXPECT_EQ(command(0x06), kReadyToSwitchOn);   // 2
  EXPECT_EQ(command(0x07), kSwitchedOn);        // 3
  EXPECT_EQ(command(0x0F), kOperationEnabled);  // 4
  EXPECT_EQ(command(0x07), kSwitchedOn);        // 5
  EXPECT_EQ(command(0x06), kReadyToSwitchOn);   // 6
  EXPECT_EQ(command(0x00), kSwitchOnDisabled);  // 7 (disable voltage)
  command(0x06);
  EXPECT_EQ(command(0x02), kSwitchOnDisabled);  // 7 (quick stop)
  command(0x06);
  EXPECT_EQ(command(0x0F), kOperationEnabled);  // 3 + 4 in one command
  EXPECT_EQ(command(0x06), kReadyToSwitchOn);   // 8
  EXPECT_EQ(command(0x0F), kOperationEnabled);
  EXPECT_EQ(command(0x00), kSwitchOnDisabled);  // 9
  command(0x06);
  command(0x07);
  EXPECT_EQ(command(0x00), kSwitchOnDisabled);  // 10 (disable voltage)
  command(0x06);
  command(0x07);
  EXPECT_EQ(command(0x02), kSwitchOnDisabled);  // 10 (quick stop)
}

TEST_F(Cia402, QuickStopWithOptionTwoEndsInSwitchOnDisabled) {
  to_operation_enabled();
  m_.write_ok(kNode, 0x6040, 0, 0x02, 2);  // 11
  EXPECT_EQ(state(), DriveState::kQuickStopActive);
  EXPECT_EQ(drive_->snapshot().statusword & 0x6F, 0x07);
  m_.run(1);  // at rest already: the ramp ends, option 2 → 12
  EXPECT_EQ(state(), DriveState::kSwitchOnDisabled);
}

TEST_F(Cia402, QuickStopWithOptionSixStaysAndReEnables) {
  m_.write_ok(kNode, 0x605A, 0, 6, 2);
  to_operation_enabled();
  EXPECT_EQ(command(0x02), 0x0217);  // 11: ramping (not yet at rest)
  m_.run(5);
  EXPECT_EQ(m_.read_value(kNode, 0x6041, 0), kQuickStopAtRest);
  EXPECT_EQ(command(0x0F), kOperationEnabled);  // 16
  command(0x02);
  m_.run(5);
  EXPECT_EQ(command(0x00), kSwitchOnDisabled);  // 12 (disable voltage)
}

TEST_F(Cia402, FaultReactionFaultAndResetOnTheRisingEdge) {
  to_operation_enabled();
  drive_->inject_fault(0x4310, canopen::error_register::kTemperature);
  m_.run(1);  // 13, then 14 (at rest: no reaction ramp)
  auto emcy = m_.take(0x084);
  ASSERT_EQ(emcy.size(), 1U);
  EXPECT_EQ(bytes(emcy[0]), (Bytes{0x10, 0x43, 0x09, 0, 0, 0, 0, 0}));
  EXPECT_EQ(m_.read_value(kNode, 0x6041, 0), kFault);
  EXPECT_EQ(m_.read_value(kNode, 0x603F, 0), 0x4310U);
  EXPECT_EQ(m_.read_value(kNode, 0x1001, 0), 0x09U);
  // Commands other than the reset edge do nothing in fault.
  EXPECT_EQ(command(0x0F), kFault);
  EXPECT_EQ(command(0x06), kFault);
  m_.take();
  EXPECT_EQ(command(0x86), kSwitchOnDisabled);  // 15: the edge
  emcy = m_.take(0x084);
  ASSERT_EQ(emcy.size(), 1U);
  EXPECT_EQ(bytes(emcy[0]), (Bytes{0, 0, 0, 0, 0, 0, 0, 0}));  // error reset
  EXPECT_EQ(m_.read_value(kNode, 0x603F, 0), 0U);
  EXPECT_EQ(m_.read_value(kNode, 0x1001, 0), 0U);
  // Bit 7 held high is not a new edge.
  drive_->inject_fault(0x4310, canopen::error_register::kTemperature);
  m_.run(1);
  EXPECT_EQ(command(0x86), kFault);
  EXPECT_EQ(command(0x06), kFault);
  EXPECT_EQ(command(0x86), kSwitchOnDisabled);
}

TEST_F(Cia402, AFaultResetWhileTheCauseIsPresentKeepsTheFault) {
  drive_->inject_fault(0x3210, canopen::error_register::kVoltage, true);
  m_.run(1);
  EXPECT_EQ(command(0x80), kFault);
  command(0x00);
  drive_->clear_fault_cause();
  m_.run(1);
  EXPECT_EQ(command(0x80), kSwitchOnDisabled);
}

TEST_F(Cia402, TheFaultReactionBrakesAMovingMotorFirst) {
  m_.write_ok(kNode, 0x6060, 0, 1, 1);  // profile position
  m_.write_ok(kNode, 0x6081, 0, 10000, 4);
  to_operation_enabled();
  m_.write_ok(kNode, 0x607A, 0, 50000, 4);
  command(0x1F);
  m_.run(300);
  ASSERT_GT(drive_->snapshot().velocity, 9000);
  drive_->inject_fault(0x9000, 0);
  m_.run(1);
  EXPECT_EQ(state(), DriveState::kFaultReactionActive);
  EXPECT_EQ(drive_->snapshot().statusword, 0x021F);
  m_.run(200);  // 10000 counts/s at 200000 counts/s²: 50 ms
  EXPECT_EQ(state(), DriveState::kFault);
  EXPECT_EQ(drive_->snapshot().velocity, 0);
}

TEST_F(Cia402, ModesOfOperationDisplayMirrorsTheMode) {
  EXPECT_EQ(m_.read_value(kNode, 0x6061, 0), 0U);
  m_.write_ok(kNode, 0x6060, 0, 8, 1);
  EXPECT_EQ(m_.read_value(kNode, 0x6061, 0), 8U);
  to_operation_enabled();
  // CSP at its set-point: target reached and "following the command value".
  EXPECT_EQ(m_.read_value(kNode, 0x6041, 0), 0x1637U);
  m_.write_ok(kNode, 0x6060, 0, 1, 1);
  EXPECT_EQ(m_.read_value(kNode, 0x6061, 0), 1U);
  EXPECT_EQ(m_.read_value(kNode, 0x6041, 0), 0x0637U);  // PP, no set-point: target reached only
}

}  // namespace
}  // namespace softgrasp::canopen_sim
