#include "softgrasp/canopen/master.hpp"

#include <gtest/gtest.h>

#include <vector>

#include "scripted_node.hpp"
#include "softgrasp/can/virtual_bus.hpp"
#include "softgrasp/core/error.hpp"
#include "softgrasp/test_support/alloc_counter.hpp"

namespace softgrasp::canopen {
namespace {

using can::CanFrame;
using can::make_frame;
using testing::frame_text;

constexpr std::int64_t kCycle = 1'000'000;

std::vector<NodeConfig> two_nodes() {
  NodeConfig a;
  a.node = 3;
  NodeConfig b;
  b.node = 4;
  return {a, b};
}

CanFrame tpdo1(NodeId node, std::uint16_t statusword, std::int32_t position) {
  const auto p = static_cast<std::uint32_t>(position);
  return make_frame(0x180U + node,
                    {static_cast<std::uint8_t>(statusword), static_cast<std::uint8_t>(statusword >> 8),
                     static_cast<std::uint8_t>(p), static_cast<std::uint8_t>(p >> 8),
                     static_cast<std::uint8_t>(p >> 16), static_cast<std::uint8_t>(p >> 24)});
}

TEST(Master, RejectsBadNodeLists) {
  std::vector<NodeConfig> nodes = two_nodes();
  nodes[1].node = 3;
  EXPECT_THROW(Master(nodes, 0), core::InputError);
  nodes[1].node = 0;
  EXPECT_THROW(Master(nodes, 0), core::InputError);
  EXPECT_THROW(Master(std::span<const NodeConfig>(), 0), core::InputError);
}

TEST(Master, ACycleIsTheRpdosThenSync) {
  const auto nodes = two_nodes();
  Master master(nodes, 0);
  master.request_all(DriveRequest::kEnable);
  master.process(tpdo1(3, 0x0250, 1000));
  master.process(tpdo1(4, 0x0231, -5));
  const std::array<std::int32_t, 2> targets{7, 8};
  const auto out = master.write_cycle(targets, kCycle);
  ASSERT_EQ(out.size(), 3U);
  EXPECT_EQ(frame_text(out[0]), "203 [6] 06 00 E8 03 00 00");  // shutdown, hold 1000
  EXPECT_EQ(frame_text(out[1]), "204 [6] 07 00 FB FF FF FF");  // switch on, hold -5
  EXPECT_EQ(frame_text(out[2]), "080 [0]");
  EXPECT_EQ(master.status(0).missed_cycles, 0U);
  (void)master.write_cycle(targets, 2 * kCycle);
  EXPECT_EQ(master.status(0).missed_cycles, 1U) << "no TPDO1 in the second cycle";
}

TEST(Master, DispatchesEmcyHeartbeatAndVelocity) {
  const auto nodes = two_nodes();
  Master master(nodes, 0);
  master.process(make_frame(0x284, {0x10, 0x00, 0x00, 0x00}));
  EXPECT_EQ(master.status(1).feedback.velocity_actual, 16);
  master.process(make_frame(0x083, {0x11, 0x86, 0x20, 0, 0, 0, 0, 0}));
  EXPECT_EQ(master.status(0).last_emcy.error_code, 0x8611);
  EXPECT_TRUE(master.status(0).emcy_active);
  EXPECT_EQ(master.take_events(0).node, node_event::kEmcy);
  EXPECT_EQ(master.take_events(0).node, 0) << "taken";
  master.process(make_frame(0x083, {0x00, 0x00, 0x00, 0, 0, 0, 0, 0}));
  EXPECT_FALSE(master.status(0).emcy_active);
  EXPECT_EQ(master.take_events(0).node, node_event::kEmcyCleared);
  CanFrame hb = make_frame(0x704, {0x05});
  hb.time_ns = 10;
  master.process(hb);
  hb.data[0] = 0x00;
  master.process(hb);
  EXPECT_EQ(master.take_events(1).node, node_event::kReset);
  EXPECT_EQ(master.drive(1).requested(), DriveRequest::kDisable)
      << "a reset node does not re-enable by itself";
  master.process(make_frame(0x585, {0x60, 0, 0, 0, 0, 0, 0, 0}));  // not ours
  master.process(make_frame(0x080, {}));                           // a SYNC
  master.process(make_frame(0x183, {0x37}));                       // too short
  EXPECT_EQ(master.counters().frames_ignored, 2U);
  EXPECT_EQ(master.counters().malformed_pdos, 1U);
}

TEST(Master, HeartbeatLossIsANodeEvent) {
  std::vector<NodeConfig> nodes = two_nodes();
  nodes[0].heartbeat_period_ns = 10 * kCycle;
  nodes[1].heartbeat_period_ns = 0;
  Master master(nodes, 0);
  master.request_all(DriveRequest::kEnable);
  for (int i = 1; i <= 15; ++i) (void)master.write_cycle({}, i * kCycle);
  EXPECT_EQ(master.take_events(0).node, 0);
  (void)master.write_cycle({}, 16 * kCycle);
  EXPECT_EQ(master.take_events(0).node, node_event::kHeartbeatLost);
  EXPECT_EQ(master.heartbeat(0).liveness, NodeLiveness::kLost);
  EXPECT_EQ(master.drive(0).requested(), DriveRequest::kDisable);
  EXPECT_EQ(master.drive(1).requested(), DriveRequest::kEnable);
  EXPECT_EQ(master.heartbeat(1).liveness, NodeLiveness::kUnwatched);
}

/// Two drives played frame by frame on a second channel of a virtual bus:
/// after each SYNC they answer TPDO1 with the state the last controlword
/// leads to, and the test checks every RPDO the master sent.
TEST(Master, EnablesTwoDrivesOverTheVirtualBusWithoutATargetJump) {
  static std::int64_t now = 0;
  can::VirtualBusOptions options;
  options.clock = +[]() noexcept { return now; };
  can::VirtualBus bus(options);
  auto master_channel = bus.open_channel("master");
  auto drives = bus.open_channel("drives");
  const auto nodes = two_nodes();
  Master master(nodes, 0);
  master.request_all(DriveRequest::kEnable);

  std::array<std::uint16_t, 2> statusword{0x0250, 0x0250};
  const std::array<std::int32_t, 2> actual{1000, -2000};
  const auto next_state = [](std::uint16_t sw, std::uint16_t cw) -> std::uint16_t {
    if (cw == 0x0006 && sw == 0x0250) return 0x0231;
    if (cw == 0x0007 && sw == 0x0231) return 0x0233;
    if (cw == 0x000F && (sw == 0x0233 || sw == 0x1237)) return 0x1237;
    return sw;
  };
  std::vector<std::string> sent;
  std::vector<std::array<std::int32_t, 2>> targets_sent;
  for (int cycle = 1; cycle <= 6; ++cycle) {
    now = cycle * kCycle;
    CanFrame frame;
    while (master_channel->receive(frame) == can::IoStatus::kOk) master.process(frame);
    const std::array<std::int32_t, 2> commanded{1000 + cycle, -2000 - cycle};
    for (const CanFrame& f : master.write_cycle(commanded, now))
      ASSERT_EQ(master_channel->send(f), can::IoStatus::kOk);
    // The drives' side: RPDOs, then the SYNC, then their TPDO1s.
    std::array<std::uint16_t, 2> controlword{};
    std::array<std::int32_t, 2> target{};
    for (int k = 0; k < 3; ++k) {
      ASSERT_EQ(drives->receive(frame), can::IoStatus::kOk);
      sent.push_back(frame_text(frame));
      if (frame.id == 0x203 || frame.id == 0x204) {
        const std::size_t i = frame.id - 0x203;
        controlword[i] = static_cast<std::uint16_t>(frame.data[0] | frame.data[1] << 8);
        target[i] = static_cast<std::int32_t>(frame.data[2] | frame.data[3] << 8 | frame.data[4] << 16 |
                                              static_cast<std::uint32_t>(frame.data[5]) << 24);
      }
    }
    EXPECT_EQ(sent.back(), "080 [0]") << "SYNC last";
    targets_sent.push_back(target);
    for (std::size_t i = 0; i < 2; ++i) {
      statusword[i] = next_state(statusword[i], controlword[i]);
      ASSERT_EQ(drives->send(tpdo1(static_cast<NodeId>(3 + i), statusword[i], actual[i])),
                can::IoStatus::kOk);
    }
  }
  // Cycle 1 read nothing yet (statusword 0: not ready, 0x00); then 0x06, 0x07, 0x0F, 0x0F.
  EXPECT_EQ(sent[0], "203 [6] 00 00 00 00 00 00");
  EXPECT_EQ(sent[3], "203 [6] 06 00 E8 03 00 00");
  EXPECT_EQ(sent[6], "203 [6] 07 00 E8 03 00 00");
  EXPECT_EQ(sent[9], "203 [6] 0F 00 E8 03 00 00");
  EXPECT_EQ(sent[12], "203 [6] 0F 00 E8 03 00 00")
      << "the cycle that sees Operation enabled holds the actual";
  EXPECT_EQ(targets_sent[5][0], 1006) << "following from the next cycle";
  EXPECT_EQ(targets_sent[5][1], -2006);
  EXPECT_TRUE(master.all_following());
  EXPECT_EQ(master.take_events(0).drive, drive_event::kEnabled);
}

TEST(Master, TheGripperInProfilePositionGetsTheSetpointHandshake) {
  std::vector<NodeConfig> nodes = two_nodes();
  nodes[1].node = 9;
  nodes[1].mode = OperationMode::kProfilePosition;
  Master master(nodes, 0);
  master.request_all(DriveRequest::kEnable);
  const std::array<std::int32_t, 2> targets{10, 700};
  master.process(tpdo1(9, 0x0237, 100));
  auto out = master.write_cycle(targets, kCycle);
  EXPECT_EQ(frame_text(out[1]), "209 [6] 0F 00 64 00 00 00") << "enabling cycle: hold, no set-point";
  master.process(tpdo1(9, 0x0237, 100));
  out = master.write_cycle(targets, 2 * kCycle);
  EXPECT_EQ(frame_text(out[1]), "209 [6] 3F 00 BC 02 00 00") << "new set-point 700, change immediately";
  master.process(tpdo1(9, 0x1237, 120));
  out = master.write_cycle(targets, 3 * kCycle);
  EXPECT_EQ(frame_text(out[1]), "209 [6] 2F 00 BC 02 00 00") << "acknowledged: bit 4 drops";
  nodes[1].mode = OperationMode::kHoming;
  EXPECT_THROW(Master(nodes, 0), core::InputError);
}

TEST(Master, ProcessAndWriteCycleAllocateNothing) {
  const auto nodes = two_nodes();
  Master master(nodes, 0);
  master.request_all(DriveRequest::kEnable);
  const std::array<std::int32_t, 2> targets{1, 2};
  const CanFrame frames[] = {tpdo1(3, 0x1237, 5), tpdo1(4, 0x0218, 6), make_frame(0x283, {1, 2, 3, 4}),
                             make_frame(0x084, {0x10, 0x23, 0x02, 0, 0, 0, 0, 0}), make_frame(0x703, {0x05})};
  test_support::AllocationCounter counter;
  for (int cycle = 1; cycle <= 100; ++cycle) {
    for (const CanFrame& f : frames) master.process(f);
    (void)master.write_cycle(targets, cycle * kCycle);
    (void)master.take_events(0);
  }
  EXPECT_EQ(counter.allocations(), 0U);
}

}  // namespace
}  // namespace softgrasp::canopen
