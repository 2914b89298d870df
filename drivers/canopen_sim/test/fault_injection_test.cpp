#include <gtest/gtest.h>

#include "harness.hpp"
#include "softgrasp/canopen_sim/simulated_drive.hpp"
#include "softgrasp/test_support/alloc_counter.hpp"

namespace softgrasp::canopen_sim {
namespace {

using canopen::DriveState;
using canopen::NmtCommand;
using test::bytes;
using test::Master;
using Bytes = std::vector<std::uint8_t>;
constexpr canopen::NodeId kNode = 9;

DriveConfig config() {
  DriveConfig c;
  c.node_id = kNode;
  c.heartbeat_ms = 10;
  return c;
}

std::size_t count(const std::vector<can::CanFrame>& frames, std::uint32_t id) {
  return static_cast<std::size_t>(
      std::count_if(frames.begin(), frames.end(), [&](const auto& f) { return f.id == id; }));
}

class Faults : public test::BusTest<> {
 protected:
  /// Attaches and boots the drive, keeping the boot-up frame for the test.
  void start(const DriveConfig& c) {
    drive_ = std::make_unique<SimulatedDrive>(c);
    m_.bus().attach(*drive_);
    m_.run(1);
  }
};

TEST_F(Faults, HeartbeatsStopAndResumeWhileTheNodeKeepsItsState) {
  start(config());
  m_.run(100);
  EXPECT_EQ(count(m_.take(), 0x709), 11U);  // boot-up + 10 heartbeats
  drive_->set_silence(Silence::kHeartbeat);
  m_.run(100);
  EXPECT_EQ(count(m_.take(), 0x709), 0U);
  EXPECT_EQ(m_.read_value(kNode, 0x1000, 0), 0x00020192U);  // the rest still answers
  m_.nmt(NmtCommand::kStart, kNode);
  drive_->set_silence(Silence::kNone);
  m_.run(10);
  const auto hb = m_.take(0x709);
  ASSERT_EQ(hb.size(), 1U);
  EXPECT_EQ(bytes(hb[0]), Bytes{0x05});  // no boot-up: the state it kept
}

TEST_F(Faults, ASilentNodeSendsNothingButStillListens) {
  start(config());
  m_.take();
  drive_->set_silence(Silence::kAll);
  m_.send(can::make_frame(0x609, {0x40, 0x00, 0x10, 0x00, 0, 0, 0, 0}));
  m_.nmt(NmtCommand::kStart, kNode);
  m_.run(100);
  EXPECT_TRUE(m_.take().empty());
  EXPECT_EQ(drive_->snapshot().nmt, canopen::NmtState::kOperational);
  drive_->set_silence(Silence::kNone);
  m_.run(10);
  EXPECT_EQ(bytes(m_.take(0x709).at(0)), Bytes{0x05});
}

TEST_F(Faults, ANodeThatNeverBootsIgnoresEverythingUntilItPowersUp) {
  DriveConfig c = config();
  c.faults.never_boot = true;
  start(c);
  m_.nmt(NmtCommand::kResetNode, 0);
  m_.send(can::make_frame(0x609, {0x40, 0x00, 0x10, 0x00, 0, 0, 0, 0}));
  m_.run(500);
  EXPECT_TRUE(m_.take().empty());
  drive_->set_never_boot(false);
  m_.run(1);
  const auto frames = m_.take();
  ASSERT_EQ(frames.size(), 1U);
  EXPECT_EQ(frames[0].id, 0x709U);
  EXPECT_EQ(bytes(frames[0]), Bytes{0x00});
}

TEST_F(Faults, EverySdoToAnObjectAbortsWithTheGivenCode) {
  DriveConfig c = config();
  c.faults.sdo_abort_index = 0x6041;
  c.faults.sdo_abort_code = 0x06060000;
  start(c);
  EXPECT_EQ(bytes(m_.read(kNode, 0x6041, 0)), (Bytes{0x80, 0x41, 0x60, 0x00, 0x00, 0x00, 0x06, 0x06}));
  drive_->set_sdo_abort(0x6060, 0x08000022);
  EXPECT_EQ(Master::abort_code(m_.write(kNode, 0x6060, 0, 8, 1)), 0x08000022U);
  EXPECT_EQ(m_.read_value(kNode, 0x6041, 0), 0x0250U);  // only one object at a time
  drive_->set_sdo_abort(0, 0);
  m_.write_ok(kNode, 0x6060, 0, 8, 1);
}

TEST_F(Faults, APersistentFaultComesBackAfterAResetNode) {
  start(config());
  m_.take();
  drive_->inject_fault(0x2310, canopen::error_register::kCurrent, true);
  m_.run(1);
  EXPECT_EQ(bytes(m_.take(0x089).at(0)), (Bytes{0x10, 0x23, 0x03, 0, 0, 0, 0, 0}));
  m_.nmt(NmtCommand::kResetNode, kNode);
  const auto frames = m_.take();
  ASSERT_EQ(frames.size(), 2U);
  EXPECT_EQ(bytes(frames[0]), Bytes{0x00});  // boot-up, then the fault again
  EXPECT_EQ(frames[1].id, 0x089U);
  EXPECT_EQ(drive_->snapshot().drive, DriveState::kFault);
}

TEST_F(Faults, DroppedTpdosAndABlockedJoint) {
  DriveConfig c = config();
  c.following_error_window = 500;
  c.following_error_timeout_ms = 30;
  start(c);
  m_.configure_cyclic_pdos(kNode);
  m_.write_ok(kNode, 0x6060, 0, 8, 1);
  m_.nmt(NmtCommand::kStart, kNode);
  for (const std::uint16_t cw : {0x06, 0x07, 0x0F, 0x0F}) m_.cycle(kNode, cw, 0);
  ASSERT_EQ(drive_->snapshot().drive, DriveState::kOperationEnabled);

  drive_->set_drop_tpdos(true);
  m_.take();
  m_.sync();
  m_.run(10);
  auto frames = m_.take();
  EXPECT_EQ(count(frames, 0x189) + count(frames, 0x289), 0U);
  EXPECT_EQ(count(frames, 0x709), 1U);
  drive_->set_drop_tpdos(false);
  EXPECT_TRUE(m_.cycle(kNode, 0x0F, 0).valid);

  drive_->set_blocked(true);
  std::int32_t target = 0;
  bool faulted = false;
  for (int k = 0; k < 200 && !faulted; ++k) {
    m_.cycle(kNode, 0x0F, target += 10);
    EXPECT_EQ(drive_->snapshot().position, 0);
    for (const auto& f : m_.take()) {
      if (f.id == 0x089) {
        EXPECT_EQ(bytes(f), (Bytes{0x11, 0x86, 0x21, 0, 0, 0, 0, 0}));
        faulted = true;
      }
    }
    if (!faulted && k > 60) {
      EXPECT_EQ(drive_->snapshot().current, 800);  // pushing against the block
    }
  }
  EXPECT_TRUE(faulted);
  EXPECT_EQ(drive_->snapshot().drive, DriveState::kFault);
}

TEST_F(Faults, PerFrameHandlingAllocatesNothing) {
  start(config());
  m_.configure_cyclic_pdos(kNode);
  m_.write_ok(kNode, 0x6060, 0, 8, 1);
  m_.nmt(NmtCommand::kStart, kNode);
  for (const std::uint16_t cw : {0x06, 0x07, 0x0F, 0x0F}) m_.cycle(kNode, cw, 0);
  m_.drain();
  const auto upload = can::make_frame(0x609, {0x40, 0x08, 0x10, 0x00, 0, 0, 0, 0});
  const auto segment = can::make_frame(0x609, {0x60, 0, 0, 0, 0, 0, 0, 0});
  test_support::AllocationCounter counter;
  std::int32_t target = 0;
  for (int k = 0; k < 500; ++k) {
    m_.sync();
    m_.rpdo1(kNode, 0x0F, target += 5);
    m_.send(upload);
    m_.send(segment);
    if (k == 200) drive_->inject_fault(0x9000, 0);
    if (k == 210) m_.rpdo1(kNode, 0x80, target);
    if (k == 220) drive_->set_blocked(true);
    m_.run(1);
    m_.drain();
  }
  EXPECT_EQ(counter.allocations(), 0U);
}

}  // namespace
}  // namespace softgrasp::canopen_sim
