#include "softgrasp/can/virtual_bus.hpp"

#include <gtest/gtest.h>
#include <linux/can/error.h>

#include <vector>

#include "softgrasp/test_support/alloc_counter.hpp"

namespace softgrasp::can {
namespace {

std::int64_t g_now_ns = 0;
std::int64_t manual_clock() noexcept { return g_now_ns; }

VirtualBusOptions manual_options() {
  VirtualBusOptions options;
  options.clock = &manual_clock;
  options.receive_queue_frames = 8;
  return options;
}

/// Answers every frame with id 0x600+n by id 0x580+n (as an SDO server would),
/// and sends a heartbeat on every time step.
class EchoNode final : public VirtualNode {
 public:
  void on_frame(const CanFrame& frame, Transmitter& tx) noexcept override {
    ++frames_seen;
    if (frame.id == 0x601) {
      CanFrame reply = frame;
      reply.id = 0x581;
      tx.send(reply);
    }
  }
  void on_time(Transmitter& tx) noexcept override {
    ++time_steps;
    tx.send(make_frame(0x701, {0x05}));
  }
  int frames_seen = 0;
  int time_steps = 0;
};

TEST(VirtualBus, AFrameReachesEveryOtherChannelButNotItsSender) {
  g_now_ns = 1000;
  VirtualBus bus(manual_options());
  auto a = bus.open_channel("a");
  auto b = bus.open_channel("b");
  auto c = bus.open_channel("c");
  EXPECT_EQ(a->name(), "virtual:a");
  ASSERT_EQ(a->send(make_frame(0x123, {1, 2, 3})), IoStatus::kOk);
  CanFrame got;
  EXPECT_EQ(a->receive(got), IoStatus::kEmpty);
  for (auto* ch : {b.get(), c.get()}) {
    ASSERT_EQ(ch->receive(got), IoStatus::kOk);
    EXPECT_TRUE(same_bytes(got, make_frame(0x123, {1, 2, 3})));
    EXPECT_EQ(got.time_ns, 1000);
    EXPECT_EQ(ch->receive(got), IoStatus::kEmpty);
  }
  EXPECT_EQ(a->counters().frames_sent, 1U);
  EXPECT_EQ(b->counters().frames_received, 1U);
}

TEST(VirtualBus, NodesAnswerInBusOrderAndTimeStepsReachThem) {
  g_now_ns = 0;
  VirtualBus bus(manual_options());
  EchoNode node;
  bus.attach(node);
  auto master = bus.open_channel("master");
  std::vector<CanFrame> trace;
  bus.record_to(&trace);
  ASSERT_EQ(master->send(make_frame(0x601, {0x40, 0x00, 0x10, 0x00})), IoStatus::kOk);
  CanFrame got;
  ASSERT_EQ(master->receive(got), IoStatus::kOk);
  EXPECT_EQ(got.id, 0x581U);
  EXPECT_EQ(got.data[0], 0x40);
  g_now_ns = 1'000'000;
  ASSERT_EQ(master->receive(got), IoStatus::kOk);  // the heartbeat of the new instant
  EXPECT_EQ(got.id, 0x701U);
  EXPECT_EQ(got.time_ns, 1'000'000);
  EXPECT_EQ(node.time_steps, 1);
  ASSERT_EQ(trace.size(), 3U);
  EXPECT_EQ(trace[0].id, 0x601U);
  EXPECT_EQ(trace[1].id, 0x581U);
  EXPECT_EQ(trace[2].id, 0x701U);
}

TEST(VirtualBus, AFullReceiveQueueCountsOverrunsAndKeepsTheOldest) {
  g_now_ns = 0;
  VirtualBus bus(manual_options());
  auto a = bus.open_channel("a");
  auto b = bus.open_channel("b");
  for (std::uint8_t i = 0; i < 10; ++i) ASSERT_EQ(a->send(make_frame(0x100, {i})), IoStatus::kOk);
  EXPECT_EQ(b->counters().receive_overruns, 2U);
  CanFrame got;
  ASSERT_EQ(b->receive(got), IoStatus::kOk);
  EXPECT_EQ(got.data[0], 0);
}

TEST(VirtualBus, DroppedFramesAreLostSilentlyOnlyForTheirIdentifier) {
  g_now_ns = 0;
  VirtualBus bus(manual_options());
  auto a = bus.open_channel("a");
  auto b = bus.open_channel("b");
  bus.drop_frames(0x200, 2);
  EXPECT_EQ(a->send(make_frame(0x200, {1})), IoStatus::kOk);
  EXPECT_EQ(a->send(make_frame(0x201, {2})), IoStatus::kOk);
  EXPECT_EQ(a->send(make_frame(0x200, {3})), IoStatus::kOk);
  EXPECT_EQ(a->send(make_frame(0x200, {4})), IoStatus::kOk);
  CanFrame got;
  ASSERT_EQ(b->receive(got), IoStatus::kOk);
  EXPECT_EQ(got.data[0], 2);
  ASSERT_EQ(b->receive(got), IoStatus::kOk);
  EXPECT_EQ(got.data[0], 4);
  EXPECT_EQ(b->receive(got), IoStatus::kEmpty);
}

TEST(VirtualBus, BusOffFailsSendsAndReportsErrorFrames) {
  g_now_ns = 0;
  VirtualBus bus(manual_options());
  auto a = bus.open_channel("a");
  bus.set_bus_off(true);
  EXPECT_EQ(a->bus_state(), BusState::kBusOff);
  EXPECT_EQ(a->send(make_frame(0x100, {})), IoStatus::kBusOff);
  EXPECT_EQ(a->counters().send_failures, 1U);
  CanFrame got;
  ASSERT_EQ(a->receive(got), IoStatus::kOk);
  EXPECT_EQ(got.kind, FrameKind::kError);
  EXPECT_EQ(got.id, static_cast<std::uint32_t>(CAN_ERR_BUSOFF));
  bus.set_bus_off(false);
  ASSERT_EQ(a->receive(got), IoStatus::kOk);
  EXPECT_EQ(got.id, static_cast<std::uint32_t>(CAN_ERR_RESTARTED));
  EXPECT_EQ(a->bus_state(), BusState::kErrorActive);
  EXPECT_EQ(a->counters().error_frames_received, 2U);
}

TEST(VirtualBus, MalformedFramesAreRefused) {
  g_now_ns = 0;
  VirtualBus bus(manual_options());
  auto a = bus.open_channel("a");
  CanFrame bad = make_frame(0x100, {});
  bad.id = 0x800;  // 12 bits in a standard frame
  EXPECT_EQ(a->send(bad), IoStatus::kError);
  bad = make_frame(0x100, {});
  bad.dlc = 9;
  EXPECT_EQ(a->send(bad), IoStatus::kError);
}

TEST(VirtualBus, SendReceiveAndNodeDeliveryAllocateNothing) {
  g_now_ns = 0;
  VirtualBus bus(manual_options());
  EchoNode node;
  bus.attach(node);
  auto master = bus.open_channel("master");
  CanFrame got;
  test_support::AllocationCounter counter;
  for (int i = 0; i < 100; ++i) {
    g_now_ns += 1'000'000;
    (void)master->send(make_frame(0x601, {0x40}));
    while (master->receive(got) == IoStatus::kOk) {
    }
  }
  EXPECT_EQ(counter.allocations(), 0U);
  EXPECT_EQ(node.time_steps, 100);
}

TEST(VirtualBus, WaitReadableReturnsAtTheDeadlineOnTheRealClock) {
  VirtualBus bus;
  auto a = bus.open_channel("a");
  auto b = bus.open_channel("b");
  const std::int64_t start = monotonic_now_ns();
  EXPECT_EQ(b->wait_readable(start + 2'000'000), IoStatus::kEmpty);
  EXPECT_GE(monotonic_now_ns(), start + 2'000'000);
  ASSERT_EQ(a->send(make_frame(0x10, {})), IoStatus::kOk);
  EXPECT_EQ(b->wait_readable(monotonic_now_ns() + 1'000'000'000), IoStatus::kOk);
}

}  // namespace
}  // namespace softgrasp::can
