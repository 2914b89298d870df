// socketcan_link_probe: what the kernel answers the SocketCAN backend
// (drivers/can) when an interface has no controller, goes down and goes
// away; run as root in the test guest, on vcan0 (it removes vcan0 at the end).
//
//  - CanLink (libsocketcan over netlink) on vcan0: state, error counters and
//    restart fail with an errno (vcan has no CAN netlink attributes), and on
//    an interface that does not exist, too;
//  - `ip link set vcan0 down` under an open channel: wait_readable and
//    receive report kDown (the socket's ENETDOWN), send kDown (ENETDOWN), the
//    bus state is kDown; up again, a frame passes and the state is kUnknown;
//  - `ip link delete vcan0`: send reports kDown (ENXIO or ENODEV).
// Each errno is printed; exit status 0 if every check passed, else 1.

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

#include "softgrasp/can/can_link.hpp"
#include "softgrasp/can/socketcan_channel.hpp"
#include "softgrasp/can/virtual_bus.hpp"

namespace {

using softgrasp::can::BusState;
using softgrasp::can::IoStatus;

int g_failures = 0;

void check(bool ok, const std::string& what) {
  std::printf("%s %s\n", ok ? "ok  " : "FAIL", what.c_str());
  if (!ok) ++g_failures;
}

std::string errno_text(int error) {
  return std::string(std::strerror(error)) + " (errno " + std::to_string(error) + ")";
}

std::string status_text(IoStatus s, const softgrasp::can::SocketCanChannel& c) {
  return std::string(softgrasp::can::to_string(s)) + ", last errno " + errno_text(c.last_errno());
}

void probe_link(const char* interface) {
  auto link = softgrasp::can::open_socketcan_link(interface);
  const auto state = link->state();
  check(!state && state.error() > 0, std::string("CanLink ") + interface + ": state fails: " +
                                         (state ? "it answered" : errno_text(state.error())));
  const auto counters = link->error_counters();
  check(!counters && counters.error() > 0, std::string("CanLink ") + interface + ": error_counters fails: " +
                                               (counters ? "it answered" : errno_text(counters.error())));
  const int restart = link->restart();
  check(restart > 0, std::string("CanLink ") + interface + ": restart fails: " + errno_text(restart));
}

bool run(const char* command) {
  const int status = std::system(command);
  check(status == 0, std::string("`") + command + "`");
  return status == 0;
}

}  // namespace

int main() {
  try {
    probe_link("vcan0");
    probe_link("vcan9");

    auto channel = softgrasp::can::SocketCanChannel::open("vcan0");
    const auto frame = softgrasp::can::make_frame(0x123, {0xDE, 0xAD});
    check(channel->send(frame) == IoStatus::kOk, "vcan0 up: send kOk");

    if (run("ip link set vcan0 down")) {
      const IoStatus waited = channel->wait_readable(softgrasp::can::monotonic_now_ns() + 100'000'000);
      check(waited == IoStatus::kDown, "vcan0 down: wait_readable " + status_text(waited, *channel));
      softgrasp::can::CanFrame got;
      const IoStatus received = channel->receive(got);
      // The socket's error is reported once; after it, the queue is just empty.
      check(received == IoStatus::kDown || received == IoStatus::kEmpty,
            "vcan0 down: receive " + status_text(received, *channel));
      const IoStatus sent = channel->send(frame);
      check(sent == IoStatus::kDown && channel->last_errno() == ENETDOWN,
            "vcan0 down: send " + status_text(sent, *channel));
      check(channel->bus_state() == BusState::kDown,
            std::string("vcan0 down: bus state ") +
                std::string(softgrasp::can::to_string(channel->bus_state())));
    }
    if (run("ip link set vcan0 up")) {
      const IoStatus sent = channel->send(frame);
      check(sent == IoStatus::kOk, "vcan0 up again: send " + status_text(sent, *channel));
      check(channel->bus_state() == BusState::kUnknown,
            std::string("vcan0 up again: bus state ") +
                std::string(softgrasp::can::to_string(channel->bus_state())));
    }
    if (run("ip link delete vcan0")) {
      const IoStatus waited = channel->wait_readable(softgrasp::can::monotonic_now_ns() + 100'000'000);
      check(waited == IoStatus::kDown, "vcan0 deleted: wait_readable " + status_text(waited, *channel));
      const IoStatus sent = channel->send(frame);
      check(sent == IoStatus::kDown && (channel->last_errno() == ENXIO || channel->last_errno() == ENODEV),
            "vcan0 deleted: send " + status_text(sent, *channel));
    }
  } catch (const std::exception& e) {
    std::printf("FAIL %s\n", e.what());
    return 1;
  }
  std::printf("socketcan_link_probe: %d failed\n", g_failures);
  return g_failures == 0 ? 0 : 1;
}
