#include <gtest/gtest.h>

#include "harness.hpp"
#include "softgrasp/canopen_sim/simulated_drive.hpp"

namespace softgrasp::canopen_sim {
namespace {

using canopen::NmtCommand;
using canopen::NmtState;
using test::bytes;
using test::Master;
using Bytes = std::vector<std::uint8_t>;

DriveConfig config(canopen::NodeId id = 3) {
  DriveConfig c;
  c.node_id = id;
  c.heartbeat_ms = 100;
  return c;
}

TEST(Nmt, BootsIntoPreOperationalWithABootUpFrame) {
  Master m;
  SimulatedDrive drive(config());
  m.bus().attach(drive);
  EXPECT_TRUE(m.take().empty());
  m.run(1);
  const auto frames = m.take();
  ASSERT_EQ(frames.size(), 1U);
  EXPECT_EQ(frames[0].id, 0x703U);
  EXPECT_EQ(bytes(frames[0]), Bytes{0x00});
  EXPECT_EQ(drive.snapshot().nmt, NmtState::kPreOperational);
  EXPECT_EQ(drive.snapshot().drive, canopen::DriveState::kSwitchOnDisabled);
}

TEST(Nmt, HeartbeatsEveryPeriodFromBootUpWithTheState) {
  Master m;
  SimulatedDrive drive(config());
  m.bus().attach(drive);
  m.run(1);  // boot-up at 1 ms
  m.take();
  std::vector<std::int64_t> times;
  for (int i = 0; i < 350; ++i) {
    m.run(1);
    for (const auto& f : m.take(0x703)) {
      times.push_back(f.time_ns);
      EXPECT_EQ(bytes(f), Bytes{0x7F});
    }
  }
  ASSERT_EQ(times.size(), 3U);
  EXPECT_EQ(times[0], 101 * Master::kMs);
  EXPECT_EQ(times[1], 201 * Master::kMs);
  EXPECT_EQ(times[2], 301 * Master::kMs);
  // A new producer time restarts the period from the write; 0 stops it.
  m.write_ok(3, 0x1017, 0, 20, 2);
  m.run(20);
  ASSERT_EQ(m.take(0x703).size(), 1U);
  m.write_ok(3, 0x1017, 0, 0, 2);
  m.run(500);
  EXPECT_TRUE(m.take(0x703).empty());
}

TEST(Nmt, StartStopPreOperationalAndResets) {
  Master m;
  SimulatedDrive drive(config());
  m.bus().attach(drive);
  m.run(1);
  m.take();
  m.nmt(NmtCommand::kStart, 3);
  EXPECT_EQ(drive.snapshot().nmt, NmtState::kOperational);
  m.run(100);
  auto hb = m.take(0x703);
  ASSERT_EQ(hb.size(), 1U);
  EXPECT_EQ(bytes(hb[0]), Bytes{0x05});

  // Stopped: only NMT and heartbeats; SDO requests get no answer.
  m.nmt(NmtCommand::kStop, 0);  // broadcast
  EXPECT_EQ(drive.snapshot().nmt, NmtState::kStopped);
  m.send(can::make_frame(0x603, {0x40, 0x00, 0x10, 0x00, 0, 0, 0, 0}));
  EXPECT_TRUE(m.take(0x583).empty());
  m.run(100);
  hb = m.take(0x703);
  ASSERT_EQ(hb.size(), 1U);
  EXPECT_EQ(bytes(hb[0]), Bytes{0x04});

  // A command for another node is not for this one.
  m.nmt(NmtCommand::kEnterPreOperational, 4);
  EXPECT_EQ(drive.snapshot().nmt, NmtState::kStopped);
  m.nmt(NmtCommand::kEnterPreOperational, 3);
  EXPECT_EQ(drive.snapshot().nmt, NmtState::kPreOperational);
  EXPECT_EQ(m.read_value(3, 0x1000, 0), 0x00020192U);

  // Reset communication: boot-up again, communication objects to defaults.
  m.write_ok(3, 0x1017, 0, 50, 2);
  m.nmt(NmtCommand::kResetCommunication, 3);
  auto boot = m.take(0x703);
  ASSERT_EQ(boot.size(), 1U);
  EXPECT_EQ(bytes(boot[0]), Bytes{0x00});
  EXPECT_EQ(m.read_value(3, 0x1017, 0), 100U);

  // Reset node: the application's objects too.
  m.write_ok(3, 0x6065, 0, 77, 4);
  m.nmt(NmtCommand::kResetNode, 0);
  boot = m.take(0x703);
  ASSERT_EQ(boot.size(), 1U);
  EXPECT_EQ(bytes(boot[0]), Bytes{0x00});
  EXPECT_EQ(m.read_value(3, 0x6065, 0), 2000U);
  EXPECT_EQ(drive.snapshot().nmt, NmtState::kPreOperational);
}

/// A transmitter that is not the virtual bus (as the SocketCAN pump of the test guest is).
class RecordingTransmitter final : public can::Transmitter {
 public:
  can::IoStatus send(const can::CanFrame& frame) noexcept override {
    if (sent.size() < sent.capacity()) sent.push_back(frame);
    return can::IoStatus::kOk;
  }
  [[nodiscard]] std::int64_t now_ns() const noexcept override { return now; }
  std::vector<can::CanFrame> sent;
  std::int64_t now = 0;
};

TEST(Nmt, TheNodeNeedsNothingButFramesTimeAndATransmitter) {
  SimulatedDrive drive(config(3));
  RecordingTransmitter tx;
  tx.sent.reserve(64);
  tx.now = 5'000'000'000;  // any clock: CLOCK_MONOTONIC in the guest
  drive.on_time(tx);
  ASSERT_EQ(tx.sent.size(), 1U);
  EXPECT_EQ(tx.sent[0].id, 0x703U);
  EXPECT_EQ(bytes(tx.sent[0]), Bytes{0x00});
  tx.sent.clear();
  can::CanFrame request = can::make_frame(0x603, {0x40, 0x00, 0x10, 0x00, 0, 0, 0, 0});
  request.time_ns = tx.now;
  drive.on_frame(request, tx);
  ASSERT_EQ(tx.sent.size(), 1U);
  EXPECT_EQ(bytes(tx.sent[0]), (Bytes{0x43, 0x00, 0x10, 0x00, 0x92, 0x01, 0x02, 0x00}));
  tx.sent.clear();
  tx.now += 100'000'000;
  drive.on_time(tx);
  ASSERT_EQ(tx.sent.size(), 1U);
  EXPECT_EQ(bytes(tx.sent[0]), Bytes{0x7F});
}

TEST(Nmt, DrivesOnOneBusAnswerOnlyForThemselves) {
  Master m;
  DriveConfig a = config(1);
  DriveConfig b = config(2);
  SimulatedDrive one(a);
  SimulatedDrive two(b);
  m.bus().attach(one);
  m.bus().attach(two);
  m.run(1);
  const auto boot = m.take();
  ASSERT_EQ(boot.size(), 2U);
  EXPECT_EQ(boot[0].id, 0x701U);
  EXPECT_EQ(boot[1].id, 0x702U);
  EXPECT_EQ(m.read_value(2, 0x1017, 0), 100U);  // one answer, from node 2
  m.nmt(NmtCommand::kStart, 1);
  EXPECT_EQ(one.snapshot().nmt, NmtState::kOperational);
  EXPECT_EQ(two.snapshot().nmt, NmtState::kPreOperational);
  m.nmt(NmtCommand::kStart, 0);
  EXPECT_EQ(two.snapshot().nmt, NmtState::kOperational);
  m.bus().detach(one);
  m.bus().detach(two);
}

}  // namespace
}  // namespace softgrasp::canopen_sim
