#include "softgrasp/can/socketcan_channel.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <linux/can.h>
#include <linux/can/error.h>
#include <linux/can/raw.h>

#include <cstring>
#include <string>

#include "fake_socket_api.hpp"
#include "softgrasp/can/can_link.hpp"
#include "softgrasp/can/error_frame.hpp"
#include "softgrasp/core/error.hpp"
#include "softgrasp/test_support/alloc_counter.hpp"

namespace softgrasp::can {
namespace {

using testing::FakeSocketApi;
using ::testing::HasSubstr;
using testing::kernel_frame;

constexpr std::int64_t kMs = 1'000'000;

class SocketCanChannelTest : public ::testing::Test {
 protected:
  std::unique_ptr<SocketCanChannel> open(const SocketCanOptions& options = {}) {
    return SocketCanChannel::open("vcan0", options, api_);
  }
  /// The message of the core::InputError / core::SystemError that open() throws.
  template <class Error>
  std::string open_error(std::string_view name, const SocketCanOptions& options = {}) {
    try {
      (void)SocketCanChannel::open(name, options, api_);
    } catch (const Error& e) {
      return e.what();
    }
    return "(no exception)";
  }
  FakeSocketApi api_;
};

// --- open ------------------------------------------------------------------

TEST_F(SocketCanChannelTest, OpensANonBlockingRawSocketBoundToTheInterface) {
  auto channel = open();
  EXPECT_EQ(api_.socket_domain, PF_CAN);
  EXPECT_EQ(api_.socket_type, SOCK_RAW | SOCK_NONBLOCK | SOCK_CLOEXEC);
  EXPECT_EQ(api_.socket_protocol, CAN_RAW);
  EXPECT_EQ(api_.bound.can_family, AF_CAN);
  EXPECT_EQ(api_.bound.can_ifindex, static_cast<int>(FakeSocketApi::kIndex));
  EXPECT_EQ(api_.option(SOL_CAN_RAW, CAN_RAW_FILTER), nullptr) << "no filters: the kernel's pass-all default";
  EXPECT_EQ(api_.option_value<can_err_mask_t>(SOL_CAN_RAW, CAN_RAW_ERR_FILTER),
            CAN_ERR_TX_TIMEOUT | CAN_ERR_CRTL | CAN_ERR_BUSOFF | CAN_ERR_RESTARTED);
  EXPECT_EQ(api_.option_value<int>(SOL_CAN_RAW, CAN_RAW_RECV_OWN_MSGS), 0);
  EXPECT_EQ(api_.option(SOL_SOCKET, SO_RCVBUF), nullptr);
  EXPECT_EQ(api_.option_value<int>(SOL_SOCKET, SO_TIMESTAMPNS), 1);
  EXPECT_EQ(api_.option_value<int>(SOL_SOCKET, SO_RXQ_OVFL), 1);
  EXPECT_EQ(channel->name(), "vcan0");
  EXPECT_EQ(channel->bus_state(), BusState::kUnknown);
  EXPECT_EQ(api_.closed, 0);
  channel.reset();
  EXPECT_EQ(api_.closed, 1);
}

TEST_F(SocketCanChannelTest, SetsFiltersErrorMaskOwnMessagesAndReceiveBuffer) {
  SocketCanOptions options;
  options.filters = {ReceiveFilter{.id = 0x100, .mask = 0x700, .extended = false, .invert = false},
                     ReceiveFilter{.id = 0x18FF0000, .mask = 0x1FFF0000, .extended = true, .invert = false},
                     ReceiveFilter{.id = 0x7E5, .mask = 0x7FF, .extended = false, .invert = true}};
  options.error_mask = error_class::kController;
  options.receive_own_messages = true;
  options.receive_buffer_bytes = 65536;
  auto channel = open(options);
  const auto* filters = api_.option(SOL_CAN_RAW, CAN_RAW_FILTER);
  ASSERT_NE(filters, nullptr);
  ASSERT_EQ(filters->value.size(), 3 * sizeof(can_filter));
  can_filter k[3];
  std::memcpy(k, filters->value.data(), sizeof k);
  EXPECT_EQ(k[0].can_id, 0x100U);
  EXPECT_EQ(k[0].can_mask, 0x700U | CAN_EFF_FLAG);
  EXPECT_EQ(k[1].can_id, 0x18FF0000U | CAN_EFF_FLAG);
  EXPECT_EQ(k[1].can_mask, 0x1FFF0000U | CAN_EFF_FLAG);
  EXPECT_EQ(k[2].can_id, 0x7E5U | CAN_INV_FILTER);
  EXPECT_EQ(k[2].can_mask, 0x7FFU | CAN_EFF_FLAG);
  EXPECT_EQ(api_.option_value<can_err_mask_t>(SOL_CAN_RAW, CAN_RAW_ERR_FILTER),
            CAN_ERR_CRTL | CAN_ERR_BUSOFF | CAN_ERR_RESTARTED)
      << "bus-off and restarted are always received";
  EXPECT_EQ(api_.option_value<int>(SOL_CAN_RAW, CAN_RAW_RECV_OWN_MSGS), 1);
  EXPECT_EQ(api_.option_value<int>(SOL_SOCKET, SO_RCVBUF), 65536);
}

TEST_F(SocketCanChannelTest, BadInterfaceNamesAreInputErrors) {
  EXPECT_THAT(open_error<core::InputError>(""), HasSubstr("CAN interface name is empty"));
  EXPECT_THAT(open_error<core::InputError>("abcdefghijklmnop"),
              HasSubstr("'abcdefghijklmnop' has 16 characters, more than the 15"));
  EXPECT_THAT(open_error<core::InputError>("can/0"), HasSubstr("'can/0' is not an interface name"));
  EXPECT_THAT(open_error<core::InputError>("virtual:arm0"),
              HasSubstr("'virtual:arm0' is not an interface name"));
  EXPECT_THAT(open_error<core::InputError>("can 0"), HasSubstr("is not an interface name"));
  EXPECT_THAT(open_error<core::InputError>(".."), HasSubstr("is not an interface name"));
  EXPECT_EQ(open_error<core::InputError>("can7"), "no CAN interface 'can7' (ip link show)");
  EXPECT_EQ(api_.closed, 1) << "the socket opened before the interface was looked up is closed";
}

TEST_F(SocketCanChannelTest, AKernelWithoutSocketCanSaysSo) {
  api_.socket_error = EAFNOSUPPORT;
  try {
    (void)open();
    FAIL() << "no exception";
  } catch (const core::SystemError& e) {
    EXPECT_EQ(e.error_number(), EAFNOSUPPORT);
    EXPECT_THAT(e.what(),
                HasSubstr("SocketCAN interface 'vcan0': socket(PF_CAN, SOCK_RAW, CAN_RAW) failed: "));
    EXPECT_THAT(e.what(), HasSubstr(std::strerror(EAFNOSUPPORT)));
    EXPECT_THAT(e.what(), HasSubstr("this kernel has no SocketCAN: modprobe can-raw, or use backend: mock"));
  }
  api_.socket_error = EPROTONOSUPPORT;
  EXPECT_THAT(open_error<core::SystemError>("vcan0"), HasSubstr("no CAN_RAW protocol: modprobe can-raw"));
  api_.socket_error = EMFILE;
  const std::string emfile = open_error<core::SystemError>("vcan0");
  EXPECT_THAT(emfile, HasSubstr(std::strerror(EMFILE)));
  EXPECT_THAT(emfile, ::testing::Not(HasSubstr("modprobe")));
  EXPECT_EQ(api_.closed, 0) << "no socket, nothing to close";
}

TEST_F(SocketCanChannelTest, EveryFailingCallOfOpenIsNamedAndTheSocketClosed) {
  api_.interface = "other";
  api_.index_error = ENOMEM;
  EXPECT_THAT(open_error<core::SystemError>("vcan0"), HasSubstr("'vcan0': if_nametoindex failed: "));
  api_.interface = "vcan0";
  SocketCanOptions options;
  options.filters = {ReceiveFilter{}};
  options.receive_buffer_bytes = 4096;
  int expected_closes = 1;
  const std::pair<int, const char*> calls[] = {{CAN_RAW_FILTER, "setsockopt(CAN_RAW_FILTER)"},
                                               {CAN_RAW_ERR_FILTER, "setsockopt(CAN_RAW_ERR_FILTER)"},
                                               {CAN_RAW_RECV_OWN_MSGS, "setsockopt(CAN_RAW_RECV_OWN_MSGS)"},
                                               {SO_RCVBUF, "setsockopt(SO_RCVBUF)"},
                                               {SO_TIMESTAMPNS, "setsockopt(SO_TIMESTAMPNS)"},
                                               {SO_RXQ_OVFL, "setsockopt(SO_RXQ_OVFL)"}};
  for (const auto& [option, name] : calls) {
    api_.failing_option = option;
    api_.option_error = ENOPROTOOPT;
    EXPECT_THAT(open_error<core::SystemError>("vcan0", options),
                HasSubstr(std::string("'vcan0': ") + name + " failed: " + std::strerror(ENOPROTOOPT)));
    EXPECT_EQ(api_.closed, ++expected_closes) << name;
  }
  api_.failing_option = -1;
  api_.bind_error = ENODEV;
  EXPECT_EQ(open_error<core::InputError>("vcan0"),
            "interface 'vcan0' is not a CAN interface (ip -details link show vcan0)");
  api_.bind_error = EADDRINUSE;
  EXPECT_THAT(open_error<core::SystemError>("vcan0"), HasSubstr("'vcan0': bind failed: "));
  EXPECT_EQ(api_.closed, expected_closes + 2);
}

TEST_F(SocketCanChannelTest, BadOptionsAreInputErrors) {
  SocketCanOptions options;
  options.filters.resize(kMaxReceiveFilters + 1);
  EXPECT_THAT(open_error<core::InputError>("vcan0", options),
              HasSubstr("filters: 513 receive filters, more than"));
  options.filters = {ReceiveFilter{},
                     ReceiveFilter{.id = 0x800, .mask = 0x7FF, .extended = false, .invert = false}};
  EXPECT_THAT(open_error<core::InputError>("vcan0", options),
              HasSubstr("filters[1]: id 0x800 / mask 0x7FF do not fit a 11-bit (standard) identifier"));
  options.filters = {ReceiveFilter{.id = 0, .mask = 0x3FFFFFFF, .extended = true, .invert = false}};
  EXPECT_THAT(open_error<core::InputError>("vcan0", options), HasSubstr("29-bit (extended)"));
  options.filters.clear();
  options.error_mask = CAN_ERR_FLAG | CAN_ERR_BUSOFF;
  EXPECT_THAT(open_error<core::InputError>("vcan0", options), HasSubstr("error_mask"));
  options.error_mask = kDefaultErrorMask;
  options.receive_buffer_bytes = std::size_t{1} << 31;
  EXPECT_THAT(open_error<core::InputError>("vcan0", options), HasSubstr("receive_buffer_bytes"));
  EXPECT_EQ(api_.socket_domain, 0) << "options are checked before any system call";
}

// --- send ------------------------------------------------------------------

TEST_F(SocketCanChannelTest, SendWritesTheKernelFrame) {
  auto channel = open();
  ASSERT_EQ(channel->send(make_frame(0x123, {0xDE, 0xAD})), IoStatus::kOk);
  CanFrame ext = make_frame(0, {1, 2, 3, 4, 5, 6, 7, 8});
  ext.id = 0x1ABCDEF0;
  ext.extended = true;
  ASSERT_EQ(channel->send(ext), IoStatus::kOk);
  ASSERT_EQ(api_.written.size(), 2U);
  EXPECT_EQ(api_.written[0].can_id, 0x123U);
  EXPECT_EQ(api_.written[0].len, 2);
  EXPECT_EQ(api_.written[0].data[1], 0xAD);
  EXPECT_EQ(api_.written[1].can_id, 0x1ABCDEF0U | CAN_EFF_FLAG);
  EXPECT_EQ(api_.written[1].data[7], 8);
  EXPECT_EQ(channel->counters().frames_sent, 2U);
  EXPECT_EQ(channel->counters().send_failures, 0U);
  EXPECT_EQ(channel->last_errno(), 0);
}

TEST_F(SocketCanChannelTest, EverySendErrnoMapsToItsStatus) {
  struct Case {
    int error;
    IoStatus status;
    BusState state;
  };
  const Case cases[] = {
      {EAGAIN, IoStatus::kTxQueueFull, BusState::kUnknown},
      {ENOBUFS, IoStatus::kTxQueueFull, BusState::kUnknown},
      {ENETDOWN, IoStatus::kDown, BusState::kDown},
      {ENXIO, IoStatus::kDown, BusState::kDown},
      {ENODEV, IoStatus::kDown, BusState::kDown},
      {EINVAL, IoStatus::kError, BusState::kUnknown},
      {EPERM, IoStatus::kError, BusState::kUnknown},
      {EMSGSIZE, IoStatus::kError, BusState::kUnknown},
  };
  for (const Case& c : cases) {
    FakeSocketApi api;
    auto channel = SocketCanChannel::open("vcan0", {}, api);
    api.write_errors = {c.error};
    EXPECT_EQ(channel->send(make_frame(0x1, {})), c.status) << std::strerror(c.error);
    EXPECT_EQ(channel->last_errno(), c.error);
    EXPECT_EQ(channel->bus_state(), c.state) << std::strerror(c.error);
    EXPECT_EQ(channel->counters().send_failures, 1U);
    EXPECT_EQ(channel->counters().frames_sent, 0U);
    EXPECT_EQ(channel->tx_queue_full(), c.status == IoStatus::kTxQueueFull ? 1U : 0U);
  }
}

TEST_F(SocketCanChannelTest, SendRetriesAnInterruptedWriteAndRefusesShortOnes) {
  auto channel = open();
  api_.write_errors = {EINTR, 0};
  EXPECT_EQ(channel->send(make_frame(0x2, {1})), IoStatus::kOk);
  EXPECT_EQ(api_.writes, 2);
  api_.write_result = 8;
  EXPECT_EQ(channel->send(make_frame(0x2, {1})), IoStatus::kError);
  EXPECT_EQ(channel->last_errno(), EIO);
  EXPECT_EQ(channel->counters().frames_sent, 1U);
  EXPECT_EQ(channel->counters().send_failures, 1U);
}

TEST_F(SocketCanChannelTest, MalformedFramesAreRefusedBeforeTheKernel) {
  auto channel = open();
  CanFrame too_long = make_frame(0x1, {});
  too_long.dlc = 9;
  CanFrame wide_id = make_frame(0x1, {});
  wide_id.id = 0x800;
  CanFrame wide_ext = make_frame(0x1, {});
  wide_ext.id = 0x20000000;
  wide_ext.extended = true;
  const CanFrame error = make_error_frame(error_class::kBusOff);
  for (const CanFrame& f : {too_long, wide_id, wide_ext, error}) {
    EXPECT_EQ(channel->send(f), IoStatus::kError);
    EXPECT_EQ(channel->last_errno(), EINVAL);
  }
  EXPECT_EQ(api_.writes, 0);
  EXPECT_EQ(channel->counters().send_failures, 4U);
}

TEST_F(SocketCanChannelTest, ErrorFramesAreWrittenOnlyWhenAskedFor) {
  SocketCanOptions options;
  options.send_error_frames = true;
  auto channel = open(options);
  ASSERT_EQ(channel->send(make_error_frame(error_class::kBusOff)), IoStatus::kOk);
  ASSERT_EQ(api_.written.size(), 1U);
  EXPECT_EQ(api_.written[0].can_id, CAN_ERR_FLAG | CAN_ERR_BUSOFF);
  EXPECT_EQ(api_.written[0].len, CAN_ERR_DLC);
}

TEST_F(SocketCanChannelTest, AnInterfaceThatCameBackLeavesTheDownState) {
  auto channel = open();
  api_.write_errors = {ENETDOWN};
  EXPECT_EQ(channel->send(make_frame(0x1, {})), IoStatus::kDown);
  EXPECT_EQ(channel->bus_state(), BusState::kDown);
  EXPECT_EQ(channel->send(make_frame(0x1, {})), IoStatus::kOk);
  EXPECT_EQ(channel->bus_state(), BusState::kUnknown);
}

// --- receive -----------------------------------------------------------------

TEST_F(SocketCanChannelTest, ReceiveTakesAFrameWithItsKernelTimeStampOnTheMonotonicClock) {
  auto channel = open();
  CanFrame got;
  EXPECT_EQ(channel->receive(got), IoStatus::kEmpty);
  EXPECT_EQ(api_.recvmsg_flags, MSG_DONTWAIT);
  const std::int64_t arrived = api_.monotonic_ns - 3 * kMs;
  api_.push(kernel_frame(0x181, {1, 2, 3}), api_.realtime_at(arrived));
  api_.push(kernel_frame(0x182 | CAN_RTR_FLAG, {}));
  ASSERT_EQ(channel->receive(got), IoStatus::kOk);
  EXPECT_TRUE(same_bytes(got, make_frame(0x181, {1, 2, 3})));
  EXPECT_EQ(got.time_ns, arrived);
  ASSERT_EQ(channel->receive(got), IoStatus::kOk);
  EXPECT_EQ(got.kind, FrameKind::kRemote);
  EXPECT_EQ(got.time_ns, 0) << "no time stamp: unknown";
  EXPECT_EQ(channel->receive(got), IoStatus::kEmpty);
  EXPECT_EQ(channel->counters().frames_received, 2U);
  EXPECT_EQ(channel->counters().error_frames_received, 0U);
}

TEST_F(SocketCanChannelTest, EveryReceiveErrnoMapsToItsStatus) {
  auto channel = open();
  CanFrame got;
  api_.push_error(ENETDOWN);
  EXPECT_EQ(channel->receive(got), IoStatus::kDown);
  EXPECT_EQ(channel->bus_state(), BusState::kDown);
  EXPECT_EQ(channel->last_errno(), ENETDOWN);
  api_.push_error(ENODEV);
  EXPECT_EQ(channel->receive(got), IoStatus::kDown);
  api_.push_error(EBADF);
  EXPECT_EQ(channel->receive(got), IoStatus::kError);
  EXPECT_EQ(channel->last_errno(), EBADF);
  api_.push_error(EINTR);
  api_.push(kernel_frame(0x10, {}));
  EXPECT_EQ(channel->receive(got), IoStatus::kOk) << "EINTR is retried";
  EXPECT_EQ(channel->bus_state(), BusState::kUnknown) << "a frame arrived: the interface is up";
  FakeSocketApi::Incoming fd_frame;
  fd_frame.frame = kernel_frame(0x10, {});
  fd_frame.size = CANFD_MTU;
  api_.push_raw(fd_frame);
  EXPECT_EQ(channel->receive(got), IoStatus::kError);
  EXPECT_EQ(channel->last_errno(), EMSGSIZE);
  can_frame long_frame = kernel_frame(0x10, {});
  long_frame.len = 9;
  api_.push(long_frame);
  EXPECT_EQ(channel->receive(got), IoStatus::kError);
  EXPECT_EQ(channel->last_errno(), EPROTO);
  EXPECT_EQ(channel->counters().frames_received, 1U);
}

TEST_F(SocketCanChannelTest, TheKernelsDropCountBecomesReceiveOverruns) {
  auto channel = open();
  CanFrame got;
  api_.push(kernel_frame(0x1, {}), api_.realtime_at(api_.monotonic_ns), 5U);
  api_.push(kernel_frame(0x2, {}));
  api_.push(kernel_frame(0x3, {}), std::nullopt, 7U);
  ASSERT_EQ(channel->receive(got), IoStatus::kOk);
  EXPECT_EQ(channel->counters().receive_overruns, 5U);
  EXPECT_EQ(got.time_ns, api_.monotonic_ns) << "both control messages are read";
  ASSERT_EQ(channel->receive(got), IoStatus::kOk);
  EXPECT_EQ(channel->counters().receive_overruns, 5U) << "a frame without the message keeps the count";
  ASSERT_EQ(channel->receive(got), IoStatus::kOk);
  EXPECT_EQ(channel->counters().receive_overruns, 7U) << "the count is the socket's total";
}

TEST_F(SocketCanChannelTest, ErrorFramesArePassedUpAndSetTheBusState) {
  auto channel = open();
  CanFrame got;
  struct Step {
    canid_t classes;
    std::uint8_t controller;
    BusState state;
  };
  const Step steps[] = {
      {CAN_ERR_CRTL, CAN_ERR_CRTL_TX_WARNING, BusState::kErrorWarning},
      {CAN_ERR_CRTL, CAN_ERR_CRTL_RX_PASSIVE, BusState::kErrorPassive},
      {CAN_ERR_CRTL, CAN_ERR_CRTL_ACTIVE, BusState::kErrorActive},
      {CAN_ERR_CRTL, CAN_ERR_CRTL_RX_OVERFLOW, BusState::kErrorActive},
      {CAN_ERR_BUSOFF, 0, BusState::kBusOff},
      {CAN_ERR_RESTARTED, 0, BusState::kErrorActive},
  };
  for (const Step& s : steps) {
    api_.push(kernel_frame(CAN_ERR_FLAG | s.classes, {0, s.controller, 0, 0, 0, 0, 0, 0}));
    ASSERT_EQ(channel->receive(got), IoStatus::kOk);
    EXPECT_EQ(got.kind, FrameKind::kError);
    EXPECT_EQ(got.id, s.classes) << "SocketCAN's error class, without the flag";
    EXPECT_EQ(got.dlc, CAN_ERR_DLC);
    EXPECT_EQ(got.data[1], s.controller);
    EXPECT_EQ(channel->bus_state(), s.state) << to_string(s.state);
  }
  EXPECT_EQ(channel->counters().error_frames_received, 6U);
  EXPECT_EQ(channel->counters().frames_received, 6U);
}

// --- time stamps -------------------------------------------------------------

TEST_F(SocketCanChannelTest, TheClockOffsetIsSampledBetweenTwoMonotonicReadsWithItsBound) {
  api_.monotonic_step_ns = 200;  // every monotonic read takes 200 ns
  auto channel = open();
  EXPECT_EQ(channel->clock_offset_uncertainty_ns(), 100);
  const std::int64_t arrived = api_.monotonic_ns - 10 * kMs;
  api_.push(kernel_frame(0x1, {}), api_.realtime_at(arrived));
  CanFrame got;
  ASSERT_EQ(channel->receive(got), IoStatus::kOk);
  EXPECT_LE(std::abs(got.time_ns - arrived), channel->clock_offset_uncertainty_ns());
}

TEST_F(SocketCanChannelTest, AWallClockStepForwardIsCaughtAtOnce) {
  auto channel = open();
  api_.realtime_minus_monotonic_ns += 1'000'000'000;  // settimeofday: +1 s
  const std::int64_t arrived = api_.monotonic_ns - kMs;
  api_.push(kernel_frame(0x1, {}), api_.realtime_at(arrived));
  CanFrame got;
  ASSERT_EQ(channel->receive(got), IoStatus::kOk);
  EXPECT_EQ(got.time_ns, arrived) << "a stamp in the future makes the channel sample the offset again";
}

TEST_F(SocketCanChannelTest, AWallClockStepBackIsCaughtByTheNextRefresh) {
  auto channel = open();
  api_.realtime_minus_monotonic_ns -= 1'000'000'000;  // -1 s
  api_.push(kernel_frame(0x1, {}), api_.realtime_at(api_.monotonic_ns));
  CanFrame got;
  ASSERT_EQ(channel->receive(got), IoStatus::kOk);
  EXPECT_EQ(got.time_ns, api_.monotonic_ns - 1'000'000'000)
      << "within the refresh period the old offset holds";
  api_.monotonic_ns += kClockOffsetRefreshNs + 1;
  api_.push(kernel_frame(0x1, {}), api_.realtime_at(api_.monotonic_ns - kMs));
  ASSERT_EQ(channel->receive(got), IoStatus::kOk);
  EXPECT_EQ(got.time_ns, api_.monotonic_ns - kMs);
}

TEST_F(SocketCanChannelTest, AStampLaterThanNowIsClampedToNow) {
  auto channel = open();
  api_.push(kernel_frame(0x1, {}), api_.realtime_at(api_.monotonic_ns + 5 * kMs));
  CanFrame got;
  ASSERT_EQ(channel->receive(got), IoStatus::kOk);
  EXPECT_EQ(got.time_ns, api_.monotonic_ns);
}

// --- wait_readable -------------------------------------------------------------

TEST_F(SocketCanChannelTest, WaitReadablePollsUntilTheDeadline) {
  auto channel = open();
  const std::int64_t start = api_.monotonic_ns;
  EXPECT_EQ(channel->wait_readable(start + 1'500 * kMs), IoStatus::kEmpty);
  EXPECT_EQ(api_.last_poll_timeout.tv_sec, 1);
  EXPECT_EQ(api_.last_poll_timeout.tv_nsec, 500 * kMs);
  EXPECT_EQ(api_.monotonic_ns, start + 1'500 * kMs) << "the fake slept the whole timeout";
  api_.push(kernel_frame(0x1, {}));
  EXPECT_EQ(channel->wait_readable(api_.monotonic_ns + 10 * kMs), IoStatus::kOk);
  EXPECT_EQ(channel->wait_readable(api_.monotonic_ns - 10 * kMs), IoStatus::kOk)
      << "a frame already waiting is found even past the deadline";
  EXPECT_EQ(api_.last_poll_timeout.tv_sec, 0);
  EXPECT_EQ(api_.last_poll_timeout.tv_nsec, 0);
  CanFrame got;
  ASSERT_EQ(channel->receive(got), IoStatus::kOk);
  EXPECT_EQ(channel->wait_readable(api_.monotonic_ns - 10 * kMs), IoStatus::kEmpty);
}

TEST_F(SocketCanChannelTest, WaitReadableRetriesEintrWithTheTimeLeft) {
  auto channel = open();
  api_.poll_errors = {EINTR};
  api_.monotonic_step_ns = kMs;  // each clock read: 1 ms later
  const std::int64_t deadline = api_.monotonic_ns + 10 * kMs;
  EXPECT_EQ(channel->wait_readable(deadline), IoStatus::kEmpty);
  EXPECT_EQ(api_.polls, 2);
  EXPECT_LT(api_.last_poll_timeout.tv_nsec, 10 * kMs);
  EXPECT_GE(api_.monotonic_ns, deadline);
}

TEST_F(SocketCanChannelTest, WaitReadableReportsSocketErrors) {
  auto channel = open();
  api_.poll_errors = {EBADF};
  EXPECT_EQ(channel->wait_readable(api_.monotonic_ns + kMs), IoStatus::kError);
  EXPECT_EQ(channel->last_errno(), EBADF);

  api_.poll_revents = POLLERR;
  api_.socket_pending_error = ENETDOWN;
  EXPECT_EQ(channel->wait_readable(api_.monotonic_ns + kMs), IoStatus::kDown);
  EXPECT_EQ(channel->bus_state(), BusState::kDown);
  EXPECT_EQ(channel->last_errno(), ENETDOWN);

  api_.poll_revents = POLLERR;
  api_.socket_pending_error = 0;
  EXPECT_EQ(channel->wait_readable(api_.monotonic_ns + kMs), IoStatus::kEmpty)
      << "no error after all: wait on";

  api_.poll_revents = POLLNVAL;
  EXPECT_EQ(channel->wait_readable(api_.monotonic_ns + kMs), IoStatus::kError);
  EXPECT_EQ(channel->last_errno(), EBADF);
  api_.poll_revents = POLLHUP;
  EXPECT_EQ(channel->wait_readable(api_.monotonic_ns + kMs), IoStatus::kDown);
  api_.poll_revents = POLLIN | POLLERR;
  EXPECT_EQ(channel->wait_readable(api_.monotonic_ns + kMs), IoStatus::kOk) << "frames first";
}

// --- bus-off and restart -----------------------------------------------------

/// A link whose restart makes the fake kernel send CAN_ERR_RESTARTED, as can_restart() does.
class FakeLink final : public CanLink {
 public:
  explicit FakeLink(FakeSocketApi& api) : api_(api) {}
  std::expected<BusState, int> state() noexcept override { return state_; }
  std::expected<ErrorCounters, int> error_counters() noexcept override { return ErrorCounters{256, 0}; }
  int restart() noexcept override {
    ++restarts;
    if (restart_error != 0) return restart_error;
    state_ = BusState::kErrorActive;
    api_.push(kernel_frame(CAN_ERR_FLAG | CAN_ERR_RESTARTED, {0, 0, 0, 0, 0, 0, 0, 0}));
    return 0;
  }
  [[nodiscard]] std::string_view name() const noexcept override { return "vcan0"; }
  int restarts = 0;
  int restart_error = 0;
  BusState state_ = BusState::kBusOff;

 private:
  FakeSocketApi& api_;
};

TEST_F(SocketCanChannelTest, BusOffRefusesSendsUntilTheRestartedFrame) {
  auto channel = open();
  FakeLink link(api_);
  EXPECT_EQ(restart_if_bus_off(*channel, link), RestartRequest::kNotNeeded);
  api_.push(kernel_frame(CAN_ERR_FLAG | CAN_ERR_BUSOFF, {0, 0, 0, 0, 0, 0, 0, 0}));
  CanFrame got;
  ASSERT_EQ(channel->receive(got), IoStatus::kOk);
  EXPECT_EQ(got.kind, FrameKind::kError);
  EXPECT_EQ(got.id, static_cast<std::uint32_t>(CAN_ERR_BUSOFF));
  EXPECT_EQ(channel->bus_state(), BusState::kBusOff);
  EXPECT_EQ(channel->send(make_frame(0x201, {1})), IoStatus::kBusOff);
  EXPECT_EQ(api_.writes, 0) << "nothing is queued for after the restart";
  EXPECT_EQ(channel->counters().send_failures, 1U);

  link.restart_error = EBUSY;
  int error = 0;
  EXPECT_EQ(restart_if_bus_off(*channel, link, &error), RestartRequest::kRefused);
  EXPECT_EQ(error, EBUSY);
  EXPECT_EQ(channel->bus_state(), BusState::kBusOff);

  link.restart_error = 0;
  EXPECT_EQ(restart_if_bus_off(*channel, link, &error), RestartRequest::kRequested);
  EXPECT_EQ(error, 0);
  EXPECT_EQ(channel->bus_state(), BusState::kBusOff) << "until the kernel says it restarted";
  ASSERT_EQ(channel->receive(got), IoStatus::kOk);
  EXPECT_EQ(got.id, static_cast<std::uint32_t>(CAN_ERR_RESTARTED));
  EXPECT_EQ(channel->bus_state(), BusState::kErrorActive);
  EXPECT_EQ(channel->send(make_frame(0x201, {1})), IoStatus::kOk);
  EXPECT_EQ(link.restarts, 2);
}

TEST_F(SocketCanChannelTest, ASupervisorCanSetTheStateTheLinkReports) {
  auto channel = open();
  FakeLink link(api_);
  channel->set_bus_state(link.state().value());
  EXPECT_EQ(channel->bus_state(), BusState::kBusOff);
  EXPECT_EQ(channel->send(make_frame(0x1, {})), IoStatus::kBusOff);
  channel->set_bus_state(BusState::kErrorActive);
  EXPECT_EQ(channel->send(make_frame(0x1, {})), IoStatus::kOk);
}

// --- the real-time contract --------------------------------------------------

TEST_F(SocketCanChannelTest, SendReceiveAndWaitAllocateNothing) {
  auto channel = open();
  for (int i = 0; i < 64; ++i) {
    api_.push(kernel_frame(0x100U + static_cast<canid_t>(i), {1, 2, 3, 4}),
              api_.realtime_at(api_.monotonic_ns), static_cast<std::uint32_t>(i));
  }
  api_.push(kernel_frame(CAN_ERR_FLAG | CAN_ERR_CRTL, {0, CAN_ERR_CRTL_TX_WARNING, 0, 0, 0, 0, 0, 0}));
  api_.write_errors.reserve(64);
  const CanFrame frame = make_frame(0x181, {1, 2, 3, 4, 5, 6, 7, 8});
  CanFrame got;
  std::size_t received = 0;
  test_support::AllocationCounter counter;
  for (int i = 0; i < 64; ++i) {
    (void)channel->send(frame);
    if (channel->wait_readable(api_.monotonic_ns + kMs) == IoStatus::kOk &&
        channel->receive(got) == IoStatus::kOk) {
      ++received;
    }
    api_.monotonic_ns += 2 * kClockOffsetRefreshNs;  // the offset is resampled on the next receive
  }
  while (channel->receive(got) == IoStatus::kOk) ++received;
  (void)channel->wait_readable(api_.monotonic_ns + kMs);
  (void)channel->counters();
  (void)channel->bus_state();
  EXPECT_EQ(counter.allocations(), 0U);
  EXPECT_EQ(received, 65U);
  EXPECT_EQ(api_.written.size(), 64U);
  EXPECT_EQ(channel->bus_state(), BusState::kErrorWarning);
}

}  // namespace
}  // namespace softgrasp::can
