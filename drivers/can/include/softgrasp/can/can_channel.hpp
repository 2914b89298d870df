#pragma once
// The transport under CANopen: one open CAN interface (as Lely's io::CanChannel).
//
// Two backends implement it: SocketCAN (a real interface, `can0`, or `vcan0`
// in the QEMU test guest) and the in-process virtual bus (virtual_bus.hpp)
// that carries the simulated drives. Everything above this interface (the
// CANopen master, the arm driver's cycle) is the same code for both.
//
// Real-time contract: send, receive and counters never block, never
// allocate and never throw; wait_readable blocks until a frame or the
// deadline, nothing else. Opening a channel is setup: it may allocate and
// throws core::SystemError / core::InputError.

#include <cstdint>
#include <string_view>

#include "softgrasp/can/can_frame.hpp"

namespace softgrasp::can {

enum class IoStatus : std::uint8_t {
  kOk = 0,
  kEmpty = 1,        ///< receive: no frame waiting; wait_readable: deadline reached
  kTxQueueFull = 2,  ///< send: the controller's queue is full (retry next cycle; counted)
  kBusOff = 3,       ///< the controller is bus-off: nothing is sent until it restarts
  kDown = 4,         ///< the interface is down or was removed
  kError = 5,        ///< any other failure (see last_errno on SocketCAN)
};

/// The controller's fault-confinement state (ISO 11898-1).
enum class BusState : std::uint8_t {
  kUnknown = 0,
  kErrorActive = 1,
  kErrorWarning = 2,  ///< an error counter reached 96
  kErrorPassive = 3,  ///< an error counter reached 128
  kBusOff = 4,        ///< the transmit error counter passed 255
  kDown = 5,          ///< interface down
};

struct ChannelCounters {
  std::uint64_t frames_sent = 0;
  std::uint64_t frames_received = 0;
  std::uint64_t error_frames_received = 0;
  std::uint64_t send_failures = 0;     ///< sends that did not reach the bus (queue full, bus-off, down)
  std::uint64_t receive_overruns = 0;  ///< frames lost because the receive queue was full
};

class CanChannel {
 public:
  CanChannel() = default;
  virtual ~CanChannel() = default;
  CanChannel(const CanChannel&) = delete;
  CanChannel& operator=(const CanChannel&) = delete;
  CanChannel(CanChannel&&) = delete;
  CanChannel& operator=(CanChannel&&) = delete;

  /// Queues one frame for transmission; does not wait for the bus.
  virtual IoStatus send(const CanFrame& frame) noexcept = 0;
  /// Takes the oldest received frame (data, remote or error frame); kEmpty if none.
  virtual IoStatus receive(CanFrame& frame) noexcept = 0;
  /// Waits until a frame can be received or until `deadline_ns`
  /// (CLOCK_MONOTONIC, absolute): kOk, kEmpty at the deadline, or a failure.
  virtual IoStatus wait_readable(std::int64_t deadline_ns) noexcept = 0;
  /// The controller's state as last known (SocketCAN: from error frames and netlink).
  [[nodiscard]] virtual BusState bus_state() const noexcept = 0;
  [[nodiscard]] virtual ChannelCounters counters() const noexcept = 0;
  /// The interface name ("can0", "virtual:arm0").
  [[nodiscard]] virtual std::string_view name() const noexcept = 0;
};

[[nodiscard]] std::string_view to_string(IoStatus status) noexcept;
[[nodiscard]] std::string_view to_string(BusState state) noexcept;

}  // namespace softgrasp::can
