#pragma once
// Link control of a SocketCAN interface over netlink (libsocketcan): the
// controller's state, its error counters, and the restart after bus-off.
//
// Behind an interface so that the bus-off path (error frame -> kBusOff ->
// restart request -> CAN_ERR_RESTARTED -> kErrorActive) runs in unit tests
// with a fake link. Not for the real-time cycle: each call opens a netlink
// socket, and a supervisor thread makes them. Virtual interfaces (vcan) have
// no controller: state, error_counters and restart fail on them (EOPNOTSUPP
// or the library's error).

#include <cstdint>
#include <expected>
#include <memory>
#include <string_view>

#include "softgrasp/can/can_channel.hpp"

namespace softgrasp::can {

/// The controller's fault-confinement counters (ISO 11898-1): error-warning
/// from 96, error-passive from 128, bus-off past 255 (transmit).
struct ErrorCounters {
  std::uint16_t transmit = 0;
  std::uint16_t receive = 0;
};

class CanLink {
 public:
  CanLink() = default;
  virtual ~CanLink() = default;
  CanLink(const CanLink&) = delete;
  CanLink& operator=(const CanLink&) = delete;
  CanLink(CanLink&&) = delete;
  CanLink& operator=(CanLink&&) = delete;

  /// The controller's state as the driver reports it (can_get_state); the error is an errno.
  [[nodiscard]] virtual std::expected<BusState, int> state() noexcept = 0;
  /// The error counters (can_get_berr_counter); the error is an errno.
  [[nodiscard]] virtual std::expected<ErrorCounters, int> error_counters() noexcept = 0;
  /// Asks the driver to restart a bus-off controller (can_do_restart, as
  /// `ip link set can0 type can restart`): 0 or an errno (EIO when the
  /// library names none). Refused unless the controller is bus-off, and by
  /// the kernel when it restarts by itself (restart-ms > 0). The kernel then
  /// sends CAN_ERR_RESTARTED, which takes a channel back to kErrorActive.
  [[nodiscard]] virtual int restart() noexcept = 0;
  [[nodiscard]] virtual std::string_view name() const noexcept = 0;
};

/// The link of SocketCAN interface `interface` (libsocketcan). Throws
/// core::InputError for a name that cannot name an interface; whether it
/// exists is found by the first call.
[[nodiscard]] std::unique_ptr<CanLink> open_socketcan_link(std::string_view interface);

/// What restart_if_bus_off did.
enum class RestartRequest : std::uint8_t {
  kNotNeeded = 0,  ///< the channel is not bus-off
  kRequested = 1,  ///< the link accepted the restart; the channel follows on CAN_ERR_RESTARTED
  kRefused = 2,    ///< the link refused (see the errno)
};

/// Bus-off recovery step for a supervisor: if `channel` is bus-off, asks
/// `link` to restart the controller. `error` receives the link's errno on kRefused.
[[nodiscard]] RestartRequest restart_if_bus_off(const CanChannel& channel, CanLink& link,
                                                int* error = nullptr) noexcept;

/// The BusState of an enum can_state value of <linux/can/netlink.h>
/// (stopped and sleeping are kDown; anything else kUnknown).
[[nodiscard]] BusState bus_state_from_netlink(int can_state) noexcept;

}  // namespace softgrasp::can
