#pragma once
// The real CAN backend: a non-blocking CAN_RAW socket bound to one SocketCAN
// interface (`can0`; `vcan0` in the test guest).
//
// What the socket is set up with at open():
//  - receive filters (CAN_RAW_FILTER), none: every frame;
//  - the error classes passed up as error frames (CAN_RAW_ERR_FILTER); bus-off
//    and restarted are always among them, since send() refuses to queue frames
//    while the controller is bus-off and only CAN_ERR_RESTARTED ends that;
//  - own frames not looped back to this socket (CAN_RAW_RECV_OWN_MSGS 0,
//    unless asked); other sockets on the host still see them (CAN_RAW_LOOPBACK
//    stays on, as candump needs);
//  - the socket receive buffer (SO_RCVBUF; the kernel doubles the value and
//    caps it at net.core.rmem_max);
//  - kernel receive time stamps (SO_TIMESTAMPNS) and the count of frames the
//    kernel dropped on this socket (SO_RXQ_OVFL).
//
// Time stamps. The kernel stamps each frame on CLOCK_REALTIME when the
// driver hands it up (SO_TIMESTAMPING offers the same software clock or a
// NIC's hardware clock, no monotonic one). receive() converts to
// CLOCK_MONOTONIC by the offset REALTIME - MONOTONIC, sampled at open
// between two MONOTONIC reads and sampled again when it is older than
// kClockOffsetRefreshNs. NTP's frequency corrections move both clocks alike,
// so the offset changes only when the wall clock is stepped (settimeofday,
// an NTP step, a leap second). Error bound: clock_offset_uncertainty_ns()
// (half the sampling window, well under a microsecond with the vDSO) as
// long as the wall clock was not stepped since the last sample; a step is
// seen at most kClockOffsetRefreshNs late, and a converted time is never
// later than the monotonic now (a stamp that would be is resampled, then
// clamped).
//
// Real-time contract: send, receive, wait_readable, bus_state and counters
// allocate nothing, throw nothing and make one system call each (wait_readable
// a second one, SO_ERROR, when poll reports a socket error; each retries on
// EINTR). Use send from one thread and receive / wait_readable from one
// thread (the same or another); bus_state and counters may be read from any.
// open() is setup: it allocates and throws core::InputError (a bad interface
// name or option) or core::SystemError (the OS refused; the message names the
// interface, the call and errno's text).

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string_view>
#include <vector>

#include "softgrasp/can/can_channel.hpp"
#include "softgrasp/can/error_frame.hpp"
#include "softgrasp/can/socket_api.hpp"

namespace softgrasp::can {

/// Passes a frame when (frame id & mask) == (id & mask), for frames of the
/// filter's format only (standard or extended); data and remote frames alike.
struct ReceiveFilter {
  /// Identifier to match (11 bits, or 29 when `extended`).
  std::uint32_t id = 0;
  /// Identifier bits that must match (11 or 29 bits).
  std::uint32_t mask = 0;
  bool extended = false;
  /// Pass the frames that do not match instead (CAN_INV_FILTER).
  bool invert = false;
};

/// Error classes passed up by default: transmit time-out, controller problems
/// (warning / passive / active), bus-off, restarted. Not the protocol, bus-error
/// and no-ACK classes: on a broken bus they come with every frame.
inline constexpr std::uint32_t kDefaultErrorMask =
    error_class::kTxTimeout | error_class::kController | error_class::kBusOff | error_class::kRestarted;

struct SocketCanOptions {
  /// Frames this channel receives (a frame passes if any filter passes it);
  /// empty: every frame. At most kMaxReceiveFilters.
  std::vector<ReceiveFilter> filters;
  /// Error classes received as error frames (error_class::*); kBusOff and
  /// kRestarted are always added.
  std::uint32_t error_mask = kDefaultErrorMask;
  /// Receive the frames this channel sent (CAN_RAW_RECV_OWN_MSGS).
  bool receive_own_messages = false;
  /// Socket receive buffer [bytes] (SO_RCVBUF); 0: the kernel's default.
  std::size_t receive_buffer_bytes = 0;
  /// Let send() write error frames (FrameKind::kError). vcan hands them to
  /// the other sockets as error frames, which is how a test injects bus-off;
  /// a real controller's driver would transmit their class bits as an
  /// identifier, so they are refused (kError, EINVAL) unless this is set.
  bool send_error_frames = false;
};

/// CAN_RAW_FILTER_MAX.
inline constexpr std::size_t kMaxReceiveFilters = 512;
/// Age after which the REALTIME - MONOTONIC offset is sampled again [ns].
inline constexpr std::int64_t kClockOffsetRefreshNs = 100'000'000;

class SocketCanChannel final : public CanChannel {
 public:
  /// Opens `interface` ("can0"). `api` must outlive the channel.
  [[nodiscard]] static std::unique_ptr<SocketCanChannel> open(std::string_view interface,
                                                              const SocketCanOptions& options = {},
                                                              SocketApi& api = system_socket_api());
  ~SocketCanChannel() override;

  /// kOk; kTxQueueFull (EAGAIN, ENOBUFS: the interface queue is full, retry
  /// later); kBusOff (known bus-off, nothing written); kDown (ENETDOWN,
  /// ENXIO, ENODEV); kError (a malformed frame, or an error frame without
  /// send_error_frames: last_errno EINVAL; any other errno).
  IoStatus send(const CanFrame& frame) noexcept override;
  /// kOk (data, remote or error frame, time_ns the kernel's stamp on
  /// CLOCK_MONOTONIC, or 0 without one); kEmpty; kDown; kError.
  /// An error frame updates bus_state() before it is returned.
  IoStatus receive(CanFrame& frame) noexcept override;
  IoStatus wait_readable(std::int64_t deadline_ns) noexcept override;
  [[nodiscard]] BusState bus_state() const noexcept override;
  [[nodiscard]] ChannelCounters counters() const noexcept override;
  [[nodiscard]] std::string_view name() const noexcept override;

  /// The errno of the last failed call (send, receive, wait_readable), 0 if none.
  [[nodiscard]] int last_errno() const noexcept;
  /// Sends that found the transmit queue full (part of counters().send_failures).
  [[nodiscard]] std::uint64_t tx_queue_full() const noexcept;
  /// The bound of the time stamps' conversion error (see above) [ns].
  [[nodiscard]] std::int64_t clock_offset_uncertainty_ns() const noexcept;
  /// Sets the state from another source, e.g. CanLink::state() read by a supervisor
  /// after open or after a restart whose CAN_ERR_RESTARTED frame was lost.
  void set_bus_state(BusState state) noexcept;

 private:
  struct Impl;
  explicit SocketCanChannel(std::unique_ptr<Impl> impl) noexcept;
  std::unique_ptr<Impl> impl_;
};

}  // namespace softgrasp::can
