#include <gtest/gtest.h>

#include <array>

#include "softgrasp/canopen/emcy.hpp"
#include "softgrasp/canopen/nmt.hpp"
#include "softgrasp/test_support/alloc_counter.hpp"

namespace softgrasp::canopen {
namespace {

using can::make_frame;

TEST(Nmt, CommandFramesForOneNodeAndForAll) {
  EXPECT_TRUE(can::same_bytes(make_nmt(NmtCommand::kStart, 3), make_frame(0x000, {0x01, 0x03})));
  EXPECT_TRUE(can::same_bytes(make_nmt(NmtCommand::kStop, 0), make_frame(0x000, {0x02, 0x00})));
  EXPECT_TRUE(
      can::same_bytes(make_nmt(NmtCommand::kEnterPreOperational, 0), make_frame(0x000, {0x80, 0x00})));
  EXPECT_TRUE(can::same_bytes(make_nmt(NmtCommand::kResetNode, 127), make_frame(0x000, {0x81, 0x7F})));
  EXPECT_TRUE(can::same_bytes(make_nmt(NmtCommand::kResetCommunication, 5), make_frame(0x000, {0x82, 0x05})));
}

constexpr std::int64_t kMs = 1'000'000;

can::CanFrame heartbeat(NodeId node, NmtState state, std::int64_t time_ns) {
  can::CanFrame frame = make_frame(0x700U + node, {static_cast<std::uint8_t>(state)});
  frame.time_ns = time_ns;
  return frame;
}

TEST(HeartbeatConsumer, LostAfterOneAndAHalfPeriodsAndRecovered) {
  HeartbeatConsumer consumer;  // 1.5 × period
  consumer.watch(3, 100 * kMs, 0);
  EXPECT_EQ(consumer.status(3).liveness, NodeLiveness::kWaiting);
  EXPECT_EQ(consumer.on_frame(heartbeat(3, NmtState::kOperational, 10 * kMs)), HeartbeatEvent::kNone);
  EXPECT_EQ(consumer.status(3).liveness, NodeLiveness::kAlive);
  EXPECT_EQ(consumer.status(3).state, NmtState::kOperational);
  EXPECT_TRUE(consumer.poll(160 * kMs).none()) << "150 ms since the last heartbeat: still alive";
  const auto lost = consumer.poll(161 * kMs);
  EXPECT_TRUE(lost.test(3));
  EXPECT_EQ(lost.count(), 1U);
  EXPECT_EQ(consumer.status(3).liveness, NodeLiveness::kLost);
  EXPECT_TRUE(consumer.poll(500 * kMs).none()) << "reported once";
  EXPECT_EQ(consumer.on_frame(heartbeat(3, NmtState::kOperational, 510 * kMs)), HeartbeatEvent::kRecovered);
  EXPECT_EQ(consumer.status(3).liveness, NodeLiveness::kAlive);
  EXPECT_EQ(consumer.status(3).losses, 1U);
}

TEST(HeartbeatConsumer, ANodeThatNeverSendsIsLost) {
  HeartbeatConsumer consumer(2.0);
  consumer.watch(7, 50 * kMs, 1000 * kMs);
  EXPECT_TRUE(consumer.poll(1100 * kMs).none());
  EXPECT_TRUE(consumer.poll(1101 * kMs).test(7));
}

TEST(HeartbeatConsumer, UnexpectedBootUpIsAReset) {
  HeartbeatConsumer consumer;
  consumer.watch(4, 100 * kMs, 0);
  consumer.expect_boot(4);
  EXPECT_EQ(consumer.on_frame(heartbeat(4, NmtState::kBootUp, 1 * kMs)), HeartbeatEvent::kBootUp);
  EXPECT_EQ(consumer.on_frame(heartbeat(4, NmtState::kPreOperational, 2 * kMs)),
            HeartbeatEvent::kStateChanged);
  EXPECT_EQ(consumer.on_frame(heartbeat(4, NmtState::kOperational, 3 * kMs)), HeartbeatEvent::kStateChanged);
  EXPECT_EQ(consumer.on_frame(heartbeat(4, NmtState::kOperational, 4 * kMs)), HeartbeatEvent::kNone);
  EXPECT_EQ(consumer.on_frame(heartbeat(4, NmtState::kBootUp, 5 * kMs)), HeartbeatEvent::kReset);
  EXPECT_EQ(consumer.status(4).resets, 1U);
  EXPECT_EQ(consumer.status(4).state, NmtState::kBootUp);
}

TEST(HeartbeatConsumer, IgnoresOtherFramesAndAllocatesNothing) {
  HeartbeatConsumer consumer;
  consumer.watch(1, 10 * kMs, 0);
  test_support::AllocationCounter counter;
  EXPECT_EQ(consumer.on_frame(make_frame(0x181, {0x05})), HeartbeatEvent::kNone);
  EXPECT_EQ(consumer.on_frame(make_frame(0x700, {0x05})), HeartbeatEvent::kNone);
  for (int i = 0; i < 100; ++i) {
    consumer.on_frame(heartbeat(1, NmtState::kOperational, i * kMs));
    (void)consumer.poll(i * kMs);
  }
  EXPECT_EQ(counter.allocations(), 0U);
  EXPECT_EQ(consumer.status(1).liveness, NodeLiveness::kAlive);
}

TEST(Emcy, DecodesAFollowingError) {
  can::CanFrame frame = make_frame(0x083, {0x11, 0x86, 0x21, 0xAA, 0xBB, 0xCC, 0xDD, 0xEE});
  frame.time_ns = 42;
  EmcyMessage message;
  ASSERT_TRUE(decode_emcy(frame, message));
  EXPECT_EQ(message.node, 3);
  EXPECT_EQ(message.error_code, 0x8611);
  EXPECT_EQ(message.error_register, 0x21);
  EXPECT_EQ(message.manufacturer, (std::array<std::uint8_t, 5>{0xAA, 0xBB, 0xCC, 0xDD, 0xEE}));
  EXPECT_EQ(message.time_ns, 42);
  EXPECT_EQ(emcy_category(message.error_code), EmcyCategory::kMonitoring);
  EXPECT_EQ(describe_emcy(message.error_code), "0x8611 following error");
  EXPECT_FALSE(is_error_reset(message));
  std::array<char, 96> text{};
  EXPECT_EQ(format_emcy(message, text), "node 3: EMCY 0x8611 (0x8611 following error), error register 0x21");
}

TEST(Emcy, KnownAndUnknownCodesByClass) {
  EXPECT_EQ(describe_emcy(0x2310), "0x2310 continuous over-current");
  EXPECT_EQ(emcy_category(0x2310), EmcyCategory::kCurrent);
  EXPECT_EQ(describe_emcy(0x2311), "0x23xx current, device output side");
  EXPECT_EQ(describe_emcy(0x2412), "0x2xxx current");
  EXPECT_EQ(describe_emcy(0x4210), "0x42xx device temperature");
  EXPECT_EQ(emcy_category(0x4210), EmcyCategory::kTemperature);
  EXPECT_EQ(describe_emcy(0x8130), "0x8130 life guard or heartbeat error");
  EXPECT_EQ(emcy_category(0x8130), EmcyCategory::kCommunication);
  EXPECT_EQ(emcy_category(0x8250), EmcyCategory::kProtocol);
  EXPECT_EQ(describe_emcy(0x8299), "0x82xx protocol error");
  EXPECT_EQ(describe_emcy(0x5530), "0x5xxx device hardware");
  EXPECT_EQ(describe_emcy(0xFF03), "0xFFxx device specific");
  EXPECT_EQ(emcy_category(0xFF03), EmcyCategory::kDeviceSpecific);
  EXPECT_EQ(emcy_category(0xF001), EmcyCategory::kAdditionalFunctions);
  EXPECT_EQ(emcy_category(0xA123), EmcyCategory::kUnknown);
  EXPECT_EQ(describe_emcy(0xA123), "unknown error code class");
  EXPECT_EQ(emcy_category(0x7305), EmcyCategory::kAdditionalModules);
}

TEST(Emcy, ErrorResetIsRecognisedAndOtherFramesAreNot) {
  EmcyMessage message;
  ASSERT_TRUE(decode_emcy(make_frame(0x085, {0x00, 0x00, 0x00, 0, 0, 0, 0, 0}), message));
  EXPECT_TRUE(is_error_reset(message));
  EXPECT_EQ(emcy_category(message.error_code), EmcyCategory::kErrorReset);
  EXPECT_FALSE(decode_emcy(make_frame(0x080, {}), message)) << "SYNC";
  EXPECT_FALSE(decode_emcy(make_frame(0x185, {1, 2, 3, 4, 5, 6}), message)) << "a TPDO";
  EXPECT_FALSE(decode_emcy(make_frame(0x085, {0x10}), message)) << "too short";
}

}  // namespace
}  // namespace softgrasp::canopen
