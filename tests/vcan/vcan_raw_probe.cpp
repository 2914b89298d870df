// Run inside the vcan guest (scripts/vcan-guest.sh): exercises the raw CAN
// socket features a SocketCAN backend relies on, against the guest's real
// Linux CAN stack, and exits 0 only if every one behaves as documented in
// the kernel's Documentation/networking/can.rst:
//   - socket(PF_CAN, SOCK_RAW, CAN_RAW) bound to vcan0;
//   - CAN_RAW_FILTER: a receiver filtered on 0x123 sees 0x123 only, an
//     unfiltered one sees every frame, in send order;
//   - CAN_RAW_ERR_FILTER accepted (vcan raises no error frames);
//   - SO_TIMESTAMPNS: each received frame carries a CLOCK_REALTIME kernel
//     timestamp between the send and the receive;
//   - loopback: the sender's own frames come back to it only with
//     CAN_RAW_RECV_OWN_MSGS, marked MSG_CONFIRM.
#include <linux/can.h>
#include <linux/can/error.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <poll.h>
#include <sys/socket.h>
#include <time.h>
#include <unistd.h>

#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <optional>

namespace {

constexpr const char* kInterface = "vcan0";
constexpr int kReceiveTimeoutMs = 2000;
constexpr canid_t kFilteredId = 0x123;
constexpr canid_t kOtherId = 0x321;

int failures = 0;

void check(bool ok, const char* what) {
  std::printf("%s: %s\n", ok ? "ok" : "FAIL", what);
  if (!ok) {
    ++failures;
  }
}

[[noreturn]] void die(const char* what) {
  std::printf("FAIL: %s: %s\n", what, std::strerror(errno));
  std::exit(1);
}

/// Nanoseconds since the epoch, CLOCK_REALTIME (the clock SO_TIMESTAMPNS uses).
std::int64_t realtime_ns() {
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

/// A raw CAN socket bound to kInterface.
int open_bound(unsigned int ifindex) {
  const int fd = socket(PF_CAN, SOCK_RAW, CAN_RAW);
  if (fd < 0) {
    die("socket(PF_CAN, SOCK_RAW, CAN_RAW)");
  }
  sockaddr_can addr{};
  addr.can_family = AF_CAN;
  addr.can_ifindex = static_cast<int>(ifindex);
  if (bind(fd, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) != 0) {
    die("bind to vcan0");
  }
  return fd;
}

void set_option(int fd, int level, int name, const void* value, socklen_t size, const char* what) {
  if (setsockopt(fd, level, name, value, size) != 0) {
    die(what);
  }
}

void send_frame(int fd, canid_t id, std::uint8_t dlc, std::uint32_t payload) {
  can_frame frame{};
  frame.can_id = id;
  frame.len = dlc;
  for (std::uint8_t i = 0; i < dlc; ++i) {
    frame.data[i] = static_cast<std::uint8_t>(payload >> (8 * (dlc - 1 - i)));
  }
  if (write(fd, &frame, sizeof frame) != static_cast<ssize_t>(sizeof frame)) {
    die("write(can_frame)");
  }
}

struct Received {
  can_frame frame;
  /// Kernel receive time, ns since the epoch (CLOCK_REALTIME); 0 if the
  /// control message was missing.
  std::int64_t stamp_ns;
  /// recvmsg's msg_flags (MSG_DONTROUTE: sent from this host, MSG_CONFIRM:
  /// sent from this very socket).
  int flags;
};

/// The next frame on fd, or nothing within timeout_ms.
std::optional<Received> receive(int fd, int timeout_ms) {
  pollfd p{fd, POLLIN, 0};
  if (poll(&p, 1, timeout_ms) <= 0) {
    return std::nullopt;
  }
  Received r{};
  iovec iov{&r.frame, sizeof r.frame};
  alignas(cmsghdr) char control[CMSG_SPACE(sizeof(timespec))];
  msghdr msg{};
  msg.msg_iov = &iov;
  msg.msg_iovlen = 1;
  msg.msg_control = control;
  msg.msg_controllen = sizeof control;
  if (recvmsg(fd, &msg, 0) != static_cast<ssize_t>(sizeof r.frame)) {
    die("recvmsg(can_frame)");
  }
  r.flags = msg.msg_flags;
  for (cmsghdr* c = CMSG_FIRSTHDR(&msg); c != nullptr; c = CMSG_NXTHDR(&msg, c)) {
    if (c->cmsg_level == SOL_SOCKET && c->cmsg_type == SCM_TIMESTAMPNS) {
      timespec ts{};
      std::memcpy(&ts, CMSG_DATA(c), sizeof ts);
      r.stamp_ns = static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
    }
  }
  return r;
}

bool is_frame(const std::optional<Received>& r, canid_t id, std::uint8_t dlc, std::uint32_t payload) {
  if (!r || r->frame.can_id != id || r->frame.len != dlc) {
    return false;
  }
  for (std::uint8_t i = 0; i < dlc; ++i) {
    if (r->frame.data[i] != static_cast<std::uint8_t>(payload >> (8 * (dlc - 1 - i)))) {
      return false;
    }
  }
  return true;
}

}  // namespace

int main() {
  const unsigned int ifindex = if_nametoindex(kInterface);
  if (ifindex == 0) {
    die("if_nametoindex(vcan0)");
  }
  const int filtered = open_bound(ifindex);
  const int all = open_bound(ifindex);
  const int sender = open_bound(ifindex);

  const can_filter filter{kFilteredId, CAN_SFF_MASK | CAN_EFF_FLAG | CAN_RTR_FLAG};
  set_option(filtered, SOL_CAN_RAW, CAN_RAW_FILTER, &filter, sizeof filter, "setsockopt(CAN_RAW_FILTER)");
  const can_err_mask_t err_mask = CAN_ERR_MASK;
  set_option(filtered, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &err_mask, sizeof err_mask,
             "setsockopt(CAN_RAW_ERR_FILTER)");
  const int on = 1;
  for (const int fd : {filtered, all, sender}) {
    set_option(fd, SOL_SOCKET, SO_TIMESTAMPNS, &on, sizeof on, "setsockopt(SO_TIMESTAMPNS)");
  }

  const std::int64_t before = realtime_ns();
  send_frame(sender, kOtherId, 2, 0xBEEF);
  send_frame(sender, kFilteredId, 4, 0xDEADBEEF);

  const auto got = receive(filtered, kReceiveTimeoutMs);
  const std::int64_t after = realtime_ns();
  check(is_frame(got, kFilteredId, 4, 0xDEADBEEF), "filtered socket receives 123#DEADBEEF");
  check(got && got->stamp_ns >= before && got->stamp_ns <= after,
        "SO_TIMESTAMPNS stamp lies between the send and the receive");
  check(got && (got->flags & MSG_DONTROUTE) != 0 && (got->flags & MSG_CONFIRM) == 0,
        "a frame from another local socket is flagged MSG_DONTROUTE, not MSG_CONFIRM");
  check(!receive(filtered, 100), "filtered socket receives nothing else (321 filtered out)");

  const auto first = receive(all, kReceiveTimeoutMs);
  const auto second = receive(all, kReceiveTimeoutMs);
  check(is_frame(first, kOtherId, 2, 0xBEEF) && is_frame(second, kFilteredId, 4, 0xDEADBEEF),
        "unfiltered socket receives 321#BEEF then 123#DEADBEEF");
  check(first && second && first->stamp_ns != 0 && first->stamp_ns <= second->stamp_ns,
        "unfiltered socket's stamps are present and in order");

  check(!receive(sender, 100), "sender does not receive its own frames by default");
  set_option(sender, SOL_CAN_RAW, CAN_RAW_RECV_OWN_MSGS, &on, sizeof on, "setsockopt(CAN_RAW_RECV_OWN_MSGS)");
  send_frame(sender, kOtherId, 1, 0x42);
  const auto own = receive(sender, kReceiveTimeoutMs);
  check(is_frame(own, kOtherId, 1, 0x42) && (own->flags & MSG_CONFIRM) != 0,
        "with CAN_RAW_RECV_OWN_MSGS the sender receives its frame, flagged MSG_CONFIRM");

  for (const int fd : {filtered, all, sender}) {
    close(fd);
  }
  std::printf("vcan_raw_probe: %d failure(s)\n", failures);
  return failures == 0 ? 0 : 1;
}
