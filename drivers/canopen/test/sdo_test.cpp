#include <gtest/gtest.h>

#include <array>
#include <vector>

#include "scripted_node.hpp"
#include "softgrasp/canopen/sdo_client.hpp"
#include "softgrasp/canopen/sdo_session.hpp"
#include "softgrasp/core/error.hpp"
#include "softgrasp/test_support/alloc_counter.hpp"

namespace softgrasp::canopen {
namespace {

using can::CanFrame;
using can::make_frame;
using testing::frame_text;

constexpr NodeId kNode = 3;
constexpr std::int64_t kTimeout = 100'000'000;

CanFrame from_server(std::initializer_list<std::uint8_t> bytes) { return make_frame(0x583, bytes); }
CanFrame to_server(std::initializer_list<std::uint8_t> bytes) { return make_frame(0x603, bytes); }

/// The client's pending request, which must be exactly `expected`.
void expect_request(SdoClient& client, const CanFrame& expected) {
  CanFrame got;
  ASSERT_TRUE(client.take_request(got)) << "expected " << frame_text(expected) << ", nothing pending";
  EXPECT_TRUE(can::same_bytes(got, expected))
      << "expected " << frame_text(expected) << ", got " << frame_text(got);
  EXPECT_FALSE(client.take_request(got)) << "a second frame is pending";
}

TEST(SdoClient, ExpeditedUploadOfTwoBytes) {
  SdoClient client(kNode, kTimeout);
  EXPECT_EQ(client.status(), SdoStatus::kIdle);
  ASSERT_TRUE(client.start_upload(0x6041, 0x00, 0));
  expect_request(client, to_server({0x40, 0x41, 0x60, 0x00, 0, 0, 0, 0}));
  EXPECT_FALSE(client.start_upload(0x6041, 0x00, 0)) << "busy";
  client.on_frame(make_frame(0x584, {0x4B, 0x41, 0x60, 0x00, 0x37, 0x06, 0, 0}));  // another node's
  EXPECT_TRUE(client.busy());
  client.on_frame(from_server({0x4B, 0x41, 0x60, 0x00, 0x37, 0x06, 0, 0}));  // n = 2, e, s
  EXPECT_EQ(client.status(), SdoStatus::kDone);
  ASSERT_EQ(client.data().size(), 2U);
  EXPECT_EQ(client.data()[0], 0x37);
  EXPECT_EQ(client.data()[1], 0x06);
  CanFrame none;
  EXPECT_FALSE(client.take_request(none));
}

TEST(SdoClient, ExpeditedUploadWithoutSizeTakesFourBytes) {
  SdoClient client(kNode, kTimeout);
  ASSERT_TRUE(client.start_upload(0x1000, 0x00, 0));
  expect_request(client, to_server({0x40, 0x00, 0x10, 0x00, 0, 0, 0, 0}));
  client.on_frame(from_server({0x42, 0x00, 0x10, 0x00, 0x92, 0x01, 0x02, 0x00}));
  ASSERT_EQ(client.status(), SdoStatus::kDone);
  EXPECT_EQ(client.data().size(), 4U);
}

TEST(SdoClient, SegmentedUploadAlternatesTheToggleAndCountsUnusedBytes) {
  SdoClient client(kNode, kTimeout);
  ASSERT_TRUE(client.start_upload(0x1008, 0x00, 0));
  expect_request(client, to_server({0x40, 0x08, 0x10, 0x00, 0, 0, 0, 0}));
  client.on_frame(from_server({0x41, 0x08, 0x10, 0x00, 10, 0, 0, 0}));  // segmented, size 10
  expect_request(client, to_server({0x60, 0, 0, 0, 0, 0, 0, 0}));
  client.on_frame(from_server({0x00, 'S', 'o', 'f', 't', 'D', 'r', 'i'}));  // t = 0, 7 bytes
  expect_request(client, to_server({0x70, 0, 0, 0, 0, 0, 0, 0}));
  client.on_frame(from_server({0x19, 'v', 'e', '!', 0, 0, 0, 0}));  // t = 1, n = 4, c
  ASSERT_EQ(client.status(), SdoStatus::kDone);
  const auto data = client.data();
  EXPECT_EQ(std::string(data.begin(), data.end()), "SoftDrive!");
}

TEST(SdoClient, ToggleErrorAbortsWith05030000) {
  SdoClient client(kNode, kTimeout);
  ASSERT_TRUE(client.start_upload(0x1008, 0x00, 0));
  expect_request(client, to_server({0x40, 0x08, 0x10, 0x00, 0, 0, 0, 0}));
  client.on_frame(from_server({0x41, 0x08, 0x10, 0x00, 14, 0, 0, 0}));
  expect_request(client, to_server({0x60, 0, 0, 0, 0, 0, 0, 0}));
  client.on_frame(from_server({0x00, 1, 2, 3, 4, 5, 6, 7}));
  expect_request(client, to_server({0x70, 0, 0, 0, 0, 0, 0, 0}));
  client.on_frame(from_server({0x00, 1, 2, 3, 4, 5, 6, 7}));  // toggle 0 again
  EXPECT_EQ(client.status(), SdoStatus::kAborted);
  EXPECT_EQ(client.abort_code(), SdoAbort::kToggleBitNotAlternated);
  EXPECT_EQ(client.abort_origin(), SdoAbortOrigin::kClient);
  expect_request(client, to_server({0x80, 0x08, 0x10, 0x00, 0x00, 0x00, 0x03, 0x05}));
}

TEST(SdoClient, SegmentedUploadShorterThanIndicatedIsAProtocolError) {
  SdoClient client(kNode, kTimeout);
  ASSERT_TRUE(client.start_upload(0x1008, 0x00, 0));
  expect_request(client, to_server({0x40, 0x08, 0x10, 0x00, 0, 0, 0, 0}));
  client.on_frame(from_server({0x41, 0x08, 0x10, 0x00, 9, 0, 0, 0}));
  expect_request(client, to_server({0x60, 0, 0, 0, 0, 0, 0, 0}));
  client.on_frame(from_server({0x01, 1, 2, 3, 4, 5, 6, 7}));  // last, 7 bytes, not 9
  EXPECT_EQ(client.status(), SdoStatus::kProtocolError);
  expect_request(client, to_server({0x80, 0x08, 0x10, 0x00, 0x00, 0x00, 0x00, 0x08}));
}

TEST(SdoClient, ReplyForAnotherObjectIsAProtocolError) {
  SdoClient client(kNode, kTimeout);
  ASSERT_TRUE(client.start_upload(0x6061, 0x00, 0));
  expect_request(client, to_server({0x40, 0x61, 0x60, 0x00, 0, 0, 0, 0}));
  client.on_frame(from_server({0x4F, 0x60, 0x60, 0x00, 8, 0, 0, 0}));
  EXPECT_EQ(client.status(), SdoStatus::kProtocolError);
  EXPECT_EQ(client.abort_code(), SdoAbort::kGeneralError);
}

TEST(SdoClient, UnknownServerCommandSpecifierAborts) {
  SdoClient client(kNode, kTimeout);
  ASSERT_TRUE(client.start_upload(0x6061, 0x00, 0));
  expect_request(client, to_server({0x40, 0x61, 0x60, 0x00, 0, 0, 0, 0}));
  client.on_frame(from_server({0x60, 0x61, 0x60, 0x00, 0, 0, 0, 0}));  // a download response
  EXPECT_EQ(client.status(), SdoStatus::kAborted);
  EXPECT_EQ(client.abort_code(), SdoAbort::kInvalidCommandSpecifier);
  expect_request(client, to_server({0x80, 0x61, 0x60, 0x00, 0x01, 0x00, 0x04, 0x05}));
}

TEST(SdoClient, ExpeditedDownloadsOfOneTwoAndFourBytes) {
  SdoClient client(kNode, kTimeout);
  const std::array<std::uint8_t, 1> one{0x08};
  ASSERT_TRUE(client.start_download(0x6060, 0x00, one, 0));
  expect_request(client, to_server({0x2F, 0x60, 0x60, 0x00, 0x08, 0, 0, 0}));
  client.on_frame(from_server({0x60, 0x60, 0x60, 0x00, 0, 0, 0, 0}));
  EXPECT_EQ(client.status(), SdoStatus::kDone);

  const std::array<std::uint8_t, 2> two{0x64, 0x00};
  ASSERT_TRUE(client.start_download(0x1017, 0x00, two, 0));
  expect_request(client, to_server({0x2B, 0x17, 0x10, 0x00, 0x64, 0x00, 0, 0}));
  client.on_frame(from_server({0x60, 0x17, 0x10, 0x00, 0, 0, 0, 0}));
  EXPECT_EQ(client.status(), SdoStatus::kDone);

  const std::array<std::uint8_t, 4> four{0x83, 0x01, 0x00, 0x80};
  ASSERT_TRUE(client.start_download(0x1400, 0x01, four, 0));
  expect_request(client, to_server({0x23, 0x00, 0x14, 0x01, 0x83, 0x01, 0x00, 0x80}));
  client.on_frame(from_server({0x60, 0x00, 0x14, 0x01, 0, 0, 0, 0}));
  EXPECT_EQ(client.status(), SdoStatus::kDone);
}

TEST(SdoClient, SegmentedDownloadSendsSizeThenToggledSegments) {
  SdoClient client(kNode, kTimeout);
  std::array<std::uint8_t, 10> bytes{};
  for (std::size_t i = 0; i < bytes.size(); ++i) bytes[i] = static_cast<std::uint8_t>(0xA0 + i);
  ASSERT_TRUE(client.start_download(0x2000, 0x01, bytes, 0));
  expect_request(client, to_server({0x21, 0x00, 0x20, 0x01, 10, 0, 0, 0}));
  client.on_frame(from_server({0x60, 0x00, 0x20, 0x01, 0, 0, 0, 0}));
  expect_request(client, to_server({0x00, 0xA0, 0xA1, 0xA2, 0xA3, 0xA4, 0xA5, 0xA6}));  // t 0, 7 bytes
  client.on_frame(from_server({0x20, 0, 0, 0, 0, 0, 0, 0}));
  expect_request(client, to_server({0x19, 0xA7, 0xA8, 0xA9, 0, 0, 0, 0}));  // t 1, n 4, c
  EXPECT_TRUE(client.busy());
  client.on_frame(from_server({0x30, 0, 0, 0, 0, 0, 0, 0}));
  EXPECT_EQ(client.status(), SdoStatus::kDone);
}

TEST(SdoClient, SegmentedDownloadWithAWrongToggleAborts) {
  SdoClient client(kNode, kTimeout);
  std::array<std::uint8_t, 10> bytes{};
  ASSERT_TRUE(client.start_download(0x2000, 0x01, bytes, 0));
  expect_request(client, to_server({0x21, 0x00, 0x20, 0x01, 10, 0, 0, 0}));
  client.on_frame(from_server({0x60, 0x00, 0x20, 0x01, 0, 0, 0, 0}));
  expect_request(client, to_server({0x00, 0, 0, 0, 0, 0, 0, 0}));
  client.on_frame(from_server({0x30, 0, 0, 0, 0, 0, 0, 0}));  // t = 1, should be 0
  EXPECT_EQ(client.status(), SdoStatus::kAborted);
  expect_request(client, to_server({0x80, 0x00, 0x20, 0x01, 0x00, 0x00, 0x03, 0x05}));
}

TEST(SdoClient, ServerAbortIsReportedWithItsCode) {
  SdoClient client(kNode, kTimeout);
  const std::array<std::uint8_t, 1> mode{0x08};
  ASSERT_TRUE(client.start_download(0x6060, 0x00, mode, 0));
  expect_request(client, to_server({0x2F, 0x60, 0x60, 0x00, 0x08, 0, 0, 0}));
  client.on_frame(from_server({0x80, 0x60, 0x60, 0x00, 0x30, 0x00, 0x09, 0x06}));
  EXPECT_EQ(client.status(), SdoStatus::kAborted);
  EXPECT_EQ(client.abort_origin(), SdoAbortOrigin::kServer);
  EXPECT_EQ(client.abort_code(), SdoAbort::kValueRangeExceeded);
  CanFrame none;
  EXPECT_FALSE(client.take_request(none)) << "no abort is answered";
}

TEST(SdoClient, TimeoutSendsAbort05040000) {
  SdoClient client(kNode, kTimeout);
  ASSERT_TRUE(client.start_upload(0x1000, 0x00, 1'000));
  expect_request(client, to_server({0x40, 0x00, 0x10, 0x00, 0, 0, 0, 0}));
  client.poll(1'000 + kTimeout - 1);
  EXPECT_TRUE(client.busy());
  client.poll(1'000 + kTimeout);
  EXPECT_EQ(client.status(), SdoStatus::kTimedOut);
  EXPECT_EQ(client.abort_code(), SdoAbort::kTimedOut);
  expect_request(client, to_server({0x80, 0x00, 0x10, 0x00, 0x00, 0x00, 0x04, 0x05}));
}

TEST(SdoClient, TimerRestartsAfterEachResponse) {
  SdoClient client(kNode, kTimeout);
  ASSERT_TRUE(client.start_upload(0x1008, 0x00, 0));
  CanFrame frame;
  ASSERT_TRUE(client.take_request(frame));
  client.poll(kTimeout / 2);
  client.on_frame(from_server({0x41, 0x08, 0x10, 0x00, 10, 0, 0, 0}));
  client.poll(kTimeout - 1);  // restarts the clock here
  client.poll(2 * kTimeout - 2);
  EXPECT_TRUE(client.busy());
  client.poll(2 * kTimeout - 1);
  EXPECT_EQ(client.status(), SdoStatus::kTimedOut);
}

TEST(SdoClient, RejectsEmptyAndOversizedDownloads) {
  SdoClient client(kNode, kTimeout);
  EXPECT_FALSE(client.start_download(0x2000, 0, std::span<const std::uint8_t>(), 0));
  std::vector<std::uint8_t> big(SdoClient::kMaxBytes + 1);
  EXPECT_FALSE(client.start_download(0x2000, 0, big, 0));
  EXPECT_EQ(client.status(), SdoStatus::kIdle);
}

TEST(SdoClient, TransfersAllocateNothing) {
  SdoClient client(kNode, kTimeout);
  CanFrame frame;
  test_support::AllocationCounter counter;
  const std::array<std::uint8_t, 10> bytes{};
  ASSERT_TRUE(client.start_download(0x2000, 0x01, bytes, 0));
  client.take_request(frame);
  client.on_frame(from_server({0x60, 0x00, 0x20, 0x01, 0, 0, 0, 0}));
  client.take_request(frame);
  client.on_frame(from_server({0x20, 0, 0, 0, 0, 0, 0, 0}));
  client.take_request(frame);
  client.on_frame(from_server({0x30, 0, 0, 0, 0, 0, 0, 0}));
  client.poll(5);
  EXPECT_EQ(client.status(), SdoStatus::kDone);
  EXPECT_EQ(counter.allocations(), 0U);
}

// --- SdoSession over a virtual bus, against a scripted node.

using Bus = testing::ScriptedBus;
using testing::ticking_clock;

TEST(SdoSession, TypedWritesAndReadsRunToCompletion) {
  Bus b;
  b.node.expect(to_server({0x2F, 0x60, 0x60, 0x00, 0x08, 0, 0, 0}),
                {from_server({0x60, 0x60, 0x60, 0x00, 0, 0, 0, 0})});
  b.node.expect(to_server({0x40, 0x61, 0x60, 0x00, 0, 0, 0, 0}),
                {from_server({0x4F, 0x61, 0x60, 0x00, 0x08, 0, 0, 0})});
  b.node.expect(to_server({0x23, 0x65, 0x60, 0x00, 0xE8, 0x03, 0, 0}),
                {from_server({0x60, 0x65, 0x60, 0x00, 0, 0, 0, 0})});
  b.node.expect(to_server({0x40, 0x00, 0x10, 0x00, 0, 0, 0, 0}),
                {from_server({0x43, 0x00, 0x10, 0x00, 0x92, 0x01, 0x02, 0x00})});
  SdoSession session(*b.channel, kNode, kTimeout, &ticking_clock);
  session.write_i8(0x6060, 0, 8);
  EXPECT_EQ(session.read_i8(0x6061, 0), 8);
  session.write_u32(0x6065, 0, 1000);
  EXPECT_EQ(session.read_u32(0x1000, 0), 0x00020192U);
  EXPECT_TRUE(b.node.finished());
  EXPECT_TRUE(b.node.mismatches().empty()) << b.node.mismatches().front();
}

TEST(SdoSession, ServerAbortThrowsNamingNodeObjectAndCode) {
  Bus b;
  b.node.expect(to_server({0x2F, 0x60, 0x60, 0x00, 0x08, 0, 0, 0}),
                {from_server({0x80, 0x60, 0x60, 0x00, 0x30, 0x00, 0x09, 0x06})});
  SdoSession session(*b.channel, kNode, kTimeout, &ticking_clock);
  try {
    session.write_i8(0x6060, 0, 8);
    FAIL() << "no exception";
  } catch (const core::SystemError& e) {
    EXPECT_STREQ(e.what(),
                 "CANopen node 3: SDO download to 0x6060:00 aborted by the node: 0x06090030 value range of "
                 "parameter exceeded");
  }
}

TEST(SdoSession, SilentNodeTimesOutAndIsSentAnAbort) {
  Bus b;
  b.node.expect(to_server({0x40, 0x00, 0x10, 0x00, 0, 0, 0, 0}));  // never answered
  b.node.expect(to_server({0x80, 0x00, 0x10, 0x00, 0x00, 0x00, 0x04, 0x05}));
  SdoSession session(*b.channel, kNode, kTimeout, &ticking_clock);
  try {
    (void)session.read_u32(0x1000, 0);
    FAIL() << "no exception";
  } catch (const core::SystemError& e) {
    EXPECT_STREQ(e.what(),
                 "CANopen node 3: SDO upload of 0x1000:00: no response within 100 ms (abort 0x05040000 SDO "
                 "protocol timed out sent)");
  }
  EXPECT_TRUE(b.node.finished());
}

TEST(SdoSession, ATransferLeftOpenByAThrowingHandlerIsAbortedBeforeTheNext) {
  Bus b;
  b.node.expect(to_server({0x40, 0x41, 0x60, 0x00, 0, 0, 0, 0}), {make_frame(0x703, {0x05})});
  b.node.expect(to_server({0x80, 0x41, 0x60, 0x00, 0x00, 0x00, 0x00, 0x08}));
  b.node.expect(to_server({0x40, 0x41, 0x60, 0x00, 0, 0, 0, 0}),
                {from_server({0x4B, 0x41, 0x60, 0x00, 0x40, 0x02, 0, 0})});
  SdoSession session(*b.channel, kNode, kTimeout, &ticking_clock);
  bool thrown = false;
  session.set_other_frame_handler([&](const CanFrame&) {
    if (!thrown) {
      thrown = true;
      throw std::runtime_error("handler");
    }
  });
  EXPECT_THROW((void)session.read_u16(0x6041, 0), std::runtime_error);
  EXPECT_EQ(session.read_u16(0x6041, 0), 0x0240);
  EXPECT_TRUE(b.node.finished());
  EXPECT_TRUE(b.node.mismatches().empty()) << b.node.mismatches().front();
}

TEST(SdoSession, WrongLengthIsReported) {
  Bus b;
  b.node.expect(to_server({0x40, 0x00, 0x10, 0x00, 0, 0, 0, 0}),
                {from_server({0x4B, 0x00, 0x10, 0x00, 1, 2, 0, 0})});
  SdoSession session(*b.channel, kNode, kTimeout, &ticking_clock);
  EXPECT_THROW((void)session.read_u32(0x1000, 0), core::SystemError);
}

TEST(SdoSession, OtherFramesGoToTheHandler) {
  Bus b;
  b.node.expect(to_server({0x40, 0x41, 0x60, 0x00, 0, 0, 0, 0}),
                {make_frame(0x703, {0x7F}), from_server({0x4B, 0x41, 0x60, 0x00, 0x40, 0x02, 0, 0})});
  SdoSession session(*b.channel, kNode, kTimeout, &ticking_clock);
  std::vector<std::uint32_t> seen;
  session.set_other_frame_handler([&](const CanFrame& f) { seen.push_back(f.id); });
  EXPECT_EQ(session.read_u16(0x6041, 0), 0x0240);
  ASSERT_EQ(seen.size(), 1U);
  EXPECT_EQ(seen[0], 0x703U);
}

}  // namespace
}  // namespace softgrasp::canopen
