#include "softgrasp/can/can_link.hpp"

#include <libsocketcan.h>
#include <linux/can/netlink.h>

#include <cerrno>
#include <string>

#include "interface_name.hpp"

namespace softgrasp::can {
namespace {

/// errno after a failed libsocketcan call; EIO when the library left none.
int last_error() noexcept { return errno != 0 ? errno : EIO; }

class SocketCanLink final : public CanLink {
 public:
  explicit SocketCanLink(std::string interface) : name_(std::move(interface)) {}

  std::expected<BusState, int> state() noexcept override {
    int value = 0;
    errno = 0;
    if (can_get_state(name_.c_str(), &value) != 0) return std::unexpected(last_error());
    return bus_state_from_netlink(value);
  }

  std::expected<ErrorCounters, int> error_counters() noexcept override {
    can_berr_counter counter{};
    errno = 0;
    if (can_get_berr_counter(name_.c_str(), &counter) != 0) return std::unexpected(last_error());
    return ErrorCounters{.transmit = counter.txerr, .receive = counter.rxerr};
  }

  int restart() noexcept override {
    errno = 0;
    return can_do_restart(name_.c_str()) != 0 ? last_error() : 0;
  }

  [[nodiscard]] std::string_view name() const noexcept override { return name_; }

 private:
  std::string name_;
};

}  // namespace

std::unique_ptr<CanLink> open_socketcan_link(std::string_view interface) {
  detail::check_interface_name(interface);
  return std::make_unique<SocketCanLink>(std::string(interface));
}

RestartRequest restart_if_bus_off(const CanChannel& channel, CanLink& link, int* error) noexcept {
  if (channel.bus_state() != BusState::kBusOff) return RestartRequest::kNotNeeded;
  const int result = link.restart();
  if (error != nullptr) *error = result;
  return result == 0 ? RestartRequest::kRequested : RestartRequest::kRefused;
}

BusState bus_state_from_netlink(int can_state) noexcept {
  switch (can_state) {
    case CAN_STATE_ERROR_ACTIVE:
      return BusState::kErrorActive;
    case CAN_STATE_ERROR_WARNING:
      return BusState::kErrorWarning;
    case CAN_STATE_ERROR_PASSIVE:
      return BusState::kErrorPassive;
    case CAN_STATE_BUS_OFF:
      return BusState::kBusOff;
    case CAN_STATE_STOPPED:
    case CAN_STATE_SLEEPING:
      return BusState::kDown;
    default:
      return BusState::kUnknown;
  }
}

}  // namespace softgrasp::can
