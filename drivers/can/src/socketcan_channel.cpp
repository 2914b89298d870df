#include "softgrasp/can/socketcan_channel.hpp"

#include <linux/can.h>
#include <linux/can/raw.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <climits>
#include <cstdio>
#include <cstring>
#include <string>
#include <utility>

#include "interface_name.hpp"
#include "softgrasp/can/socketcan_frame.hpp"
#include "softgrasp/core/error.hpp"

namespace softgrasp::can {

static_assert(kMaxReceiveFilters == CAN_RAW_FILTER_MAX);

namespace {

constexpr std::int64_t kNsPerSecond = 1'000'000'000;

std::int64_t to_ns(const timespec& ts) noexcept {
  return static_cast<std::int64_t>(ts.tv_sec) * kNsPerSecond + ts.tv_nsec;
}

bool is_queue_full(int error) noexcept { return error == EAGAIN || error == EWOULDBLOCK || error == ENOBUFS; }
/// The interface went down (ENETDOWN) or away (ENODEV on the socket, ENXIO on send).
bool is_down(int error) noexcept { return error == ENETDOWN || error == ENODEV || error == ENXIO; }

std::string hint_for(int error) {
  if (error == EAFNOSUPPORT) return ": this kernel has no SocketCAN: modprobe can-raw, or use backend: mock";
  if (error == EPROTONOSUPPORT) return ": this kernel has no CAN_RAW protocol: modprobe can-raw";
  return "";
}

[[noreturn]] void fail_call(std::string_view interface, std::string_view call, int error) {
  throw core::SystemError("SocketCAN interface '" + std::string(interface) + "': " + std::string(call) +
                              " failed: " + core::errno_text(error) + hint_for(error),
                          error);
}

void check_options(std::string_view interface, const SocketCanOptions& options) {
  const std::string where = "SocketCAN interface '" + std::string(interface) + "': ";
  if (options.filters.size() > kMaxReceiveFilters) {
    throw core::InputError(where + "filters: " + std::to_string(options.filters.size()) +
                           " receive filters, more than the " + std::to_string(kMaxReceiveFilters) +
                           " a socket takes");
  }
  for (std::size_t i = 0; i < options.filters.size(); ++i) {
    const ReceiveFilter& f = options.filters[i];
    const std::uint32_t bits = f.extended ? CAN_EFF_MASK : CAN_SFF_MASK;
    const char* format = f.extended ? "29-bit (extended)" : "11-bit (standard)";
    if ((f.id & ~bits) != 0 || (f.mask & ~bits) != 0) {
      char text[96];
      std::snprintf(text, sizeof text, "filters[%zu]: id 0x%X / mask 0x%X do not fit a %s identifier", i,
                    static_cast<unsigned>(f.id), static_cast<unsigned>(f.mask), format);
      throw core::InputError(where + text);
    }
  }
  if ((options.error_mask & ~CAN_ERR_MASK) != 0) {
    throw core::InputError(where + "error_mask: expected error classes within 0x1FFFFFFF (CAN_ERR_MASK)");
  }
  if (options.receive_buffer_bytes > static_cast<std::size_t>(INT_MAX / 2)) {
    throw core::InputError(where + "receive_buffer_bytes: " + std::to_string(options.receive_buffer_bytes) +
                           " is more than a socket buffer may be (" + std::to_string(INT_MAX / 2) + ")");
  }
}

}  // namespace

struct SocketCanChannel::Impl {
  Impl(SocketApi& socket_api, std::string interface) : api(socket_api), name(std::move(interface)) {}
  ~Impl() {
    if (fd >= 0) api.close(fd);
  }
  Impl(const Impl&) = delete;
  Impl& operator=(const Impl&) = delete;

  SocketApi& api;
  std::string name;
  int fd = -1;
  bool send_error_frames = false;

  std::atomic<BusState> state{BusState::kUnknown};
  std::atomic<std::uint64_t> frames_sent{0};
  std::atomic<std::uint64_t> frames_received{0};
  std::atomic<std::uint64_t> error_frames_received{0};
  std::atomic<std::uint64_t> send_failures{0};
  std::atomic<std::uint64_t> receive_overruns{0};
  std::atomic<std::uint64_t> tx_queue_full{0};
  std::atomic<int> last_errno{0};

  // REALTIME - MONOTONIC, and when (MONOTONIC) and how well it was sampled; receive thread only.
  std::int64_t realtime_minus_monotonic_ns = 0;
  std::int64_t offset_sampled_at_ns = 0;
  std::atomic<std::int64_t> offset_uncertainty_ns{0};

  // The receive buffers, reused by every recvmsg.
  can_frame rx{};
  alignas(
      cmsghdr) unsigned char control[CMSG_SPACE(sizeof(timespec)) + CMSG_SPACE(sizeof(std::uint32_t)) + 64]{};

  static void bump(std::atomic<std::uint64_t>& counter) noexcept {
    counter.fetch_add(1, std::memory_order_relaxed);
  }

  std::int64_t now(clockid_t clock) noexcept {
    timespec ts{};
    api.clock_gettime(clock, &ts);
    return to_ns(ts);
  }

  void sample_clock_offset() noexcept {
    const std::int64_t before = now(CLOCK_MONOTONIC);
    const std::int64_t realtime = now(CLOCK_REALTIME);
    const std::int64_t after = now(CLOCK_MONOTONIC);
    const std::int64_t half_window = (after - before + 1) / 2;
    realtime_minus_monotonic_ns = realtime - (before + (after - before) / 2);
    offset_sampled_at_ns = after;
    offset_uncertainty_ns.store(half_window, std::memory_order_relaxed);
  }

  std::int64_t to_monotonic(const timespec& stamp) noexcept {
    const std::int64_t realtime = to_ns(stamp);
    std::int64_t monotonic_now = now(CLOCK_MONOTONIC);
    if (monotonic_now - offset_sampled_at_ns > kClockOffsetRefreshNs) sample_clock_offset();
    std::int64_t t = realtime - realtime_minus_monotonic_ns;
    if (t > monotonic_now) {
      // The wall clock went back since the last sample (or the stamp is bad).
      sample_clock_offset();
      monotonic_now = offset_sampled_at_ns;
      t = std::min(realtime - realtime_minus_monotonic_ns, monotonic_now);
    }
    return t;
  }

  IoStatus failed(int error, IoStatus status) noexcept {
    last_errno.store(error, std::memory_order_relaxed);
    if (status == IoStatus::kDown) state.store(BusState::kDown, std::memory_order_relaxed);
    return status;
  }

  static IoStatus status_for(int error) noexcept {
    return is_down(error) ? IoStatus::kDown : IoStatus::kError;
  }

  /// A frame passed: the interface is up again, its controller state unknown until reported.
  void note_traffic() noexcept {
    BusState expected = BusState::kDown;
    state.compare_exchange_strong(expected, BusState::kUnknown, std::memory_order_relaxed);
  }
};

std::unique_ptr<SocketCanChannel> SocketCanChannel::open(std::string_view interface,
                                                         const SocketCanOptions& options, SocketApi& api) {
  detail::check_interface_name(interface);
  check_options(interface, options);
  auto impl = std::make_unique<Impl>(api, std::string(interface));
  impl->send_error_frames = options.send_error_frames;
  const std::string& name = impl->name;

  impl->fd = api.socket(PF_CAN, SOCK_RAW | SOCK_NONBLOCK | SOCK_CLOEXEC, CAN_RAW);
  if (impl->fd < 0) fail_call(name, "socket(PF_CAN, SOCK_RAW, CAN_RAW)", errno);

  const unsigned int index = api.if_nametoindex(name.c_str());
  if (index == 0) {
    const int error = errno;
    if (error == ENODEV || error == ENXIO) {
      throw core::InputError("no CAN interface '" + name + "' (ip link show)");
    }
    fail_call(name, "if_nametoindex", error);
  }

  const int fd = impl->fd;
  const auto set = [&](int level, int option, const void* value, socklen_t length, std::string_view what) {
    if (api.setsockopt(fd, level, option, value, length) != 0) fail_call(name, what, errno);
  };
  if (!options.filters.empty()) {
    std::vector<can_filter> filters;
    filters.reserve(options.filters.size());
    for (const ReceiveFilter& f : options.filters) {
      const canid_t format = f.extended ? CAN_EFF_FLAG : 0U;
      can_filter k{};
      k.can_id = f.id | format | (f.invert ? CAN_INV_FILTER : 0U);
      // CAN_EFF_FLAG in the mask: the frame's format must be the filter's.
      k.can_mask = f.mask | CAN_EFF_FLAG;
      filters.push_back(k);
    }
    set(SOL_CAN_RAW, CAN_RAW_FILTER, filters.data(),
        static_cast<socklen_t>(filters.size() * sizeof(can_filter)), "setsockopt(CAN_RAW_FILTER)");
  }
  const can_err_mask_t error_mask = options.error_mask | error_class::kBusOff | error_class::kRestarted;
  set(SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &error_mask, sizeof error_mask, "setsockopt(CAN_RAW_ERR_FILTER)");
  const int own = options.receive_own_messages ? 1 : 0;
  set(SOL_CAN_RAW, CAN_RAW_RECV_OWN_MSGS, &own, sizeof own, "setsockopt(CAN_RAW_RECV_OWN_MSGS)");
  if (options.receive_buffer_bytes > 0) {
    const int bytes = static_cast<int>(options.receive_buffer_bytes);
    set(SOL_SOCKET, SO_RCVBUF, &bytes, sizeof bytes, "setsockopt(SO_RCVBUF)");
  }
  const int on = 1;
  set(SOL_SOCKET, SO_TIMESTAMPNS, &on, sizeof on, "setsockopt(SO_TIMESTAMPNS)");
  set(SOL_SOCKET, SO_RXQ_OVFL, &on, sizeof on, "setsockopt(SO_RXQ_OVFL)");

  sockaddr_can address{};
  address.can_family = AF_CAN;
  address.can_ifindex = static_cast<int>(index);
  if (api.bind(fd, reinterpret_cast<const sockaddr*>(&address), sizeof address) != 0) {
    const int error = errno;
    // raw_bind answers ENODEV for an interface that is not a CAN device.
    if (error == ENODEV) {
      throw core::InputError("interface '" + name + "' is not a CAN interface (ip -details link show " +
                             name + ")");
    }
    fail_call(name, "bind", error);
  }
  impl->sample_clock_offset();
  return std::unique_ptr<SocketCanChannel>(new SocketCanChannel(std::move(impl)));
}

SocketCanChannel::SocketCanChannel(std::unique_ptr<Impl> impl) noexcept : impl_(std::move(impl)) {}
SocketCanChannel::~SocketCanChannel() = default;

IoStatus SocketCanChannel::send(const CanFrame& frame) noexcept {
  Impl& m = *impl_;
  if (!is_well_formed(frame) || (frame.kind == FrameKind::kError && !m.send_error_frames)) {
    Impl::bump(m.send_failures);
    return m.failed(EINVAL, IoStatus::kError);
  }
  if (m.state.load(std::memory_order_relaxed) == BusState::kBusOff) {
    Impl::bump(m.send_failures);
    return IoStatus::kBusOff;
  }
  const can_frame out = to_can_frame(frame);
  for (;;) {
    const ssize_t n = m.api.write(m.fd, &out, sizeof out);
    if (n == static_cast<ssize_t>(sizeof out)) {
      Impl::bump(m.frames_sent);
      m.note_traffic();
      return IoStatus::kOk;
    }
    const int error = n < 0 ? errno : EIO;  // a short write of a CAN frame: never seen, not sent
    if (error == EINTR) continue;
    Impl::bump(m.send_failures);
    if (is_queue_full(error)) {
      Impl::bump(m.tx_queue_full);
      return m.failed(error, IoStatus::kTxQueueFull);
    }
    return m.failed(error, Impl::status_for(error));
  }
}

IoStatus SocketCanChannel::receive(CanFrame& frame) noexcept {
  Impl& m = *impl_;
  for (;;) {
    iovec iov{&m.rx, sizeof m.rx};
    msghdr message{};
    message.msg_iov = &iov;
    message.msg_iovlen = 1;
    message.msg_control = m.control;
    message.msg_controllen = sizeof m.control;
    const ssize_t n = m.api.recvmsg(m.fd, &message, MSG_DONTWAIT);
    if (n < 0) {
      const int error = errno;
      if (error == EINTR) continue;
      if (error == EAGAIN || error == EWOULDBLOCK) return IoStatus::kEmpty;
      return m.failed(error, Impl::status_for(error));
    }
    const timespec* stamp = nullptr;
    timespec stamp_value{};
    for (cmsghdr* c = CMSG_FIRSTHDR(&message); c != nullptr; c = CMSG_NXTHDR(&message, c)) {
      if (c->cmsg_level != SOL_SOCKET) continue;
      if (c->cmsg_type == SCM_TIMESTAMPNS && c->cmsg_len >= CMSG_LEN(sizeof(timespec))) {
        std::memcpy(&stamp_value, CMSG_DATA(c), sizeof stamp_value);
        stamp = &stamp_value;
      } else if (c->cmsg_type == SO_RXQ_OVFL && c->cmsg_len >= CMSG_LEN(sizeof(std::uint32_t))) {
        // The socket's drop count since it was opened, on every frame once it is non-zero.
        std::uint32_t dropped = 0;
        std::memcpy(&dropped, CMSG_DATA(c), sizeof dropped);
        m.receive_overruns.store(dropped, std::memory_order_relaxed);
      }
    }
    // Not a classic frame (CAN FD is not enabled, so this is not expected): cut to CAN_MTU or short.
    if (n != static_cast<ssize_t>(CAN_MTU) || (message.msg_flags & MSG_TRUNC) != 0) {
      return m.failed(EMSGSIZE, IoStatus::kError);
    }
    const std::optional<CanFrame> got = from_can_frame(m.rx);
    if (!got) return m.failed(EPROTO, IoStatus::kError);
    frame = *got;
    frame.time_ns = stamp != nullptr ? m.to_monotonic(*stamp) : 0;
    Impl::bump(m.frames_received);
    if (frame.kind == FrameKind::kError) {
      Impl::bump(m.error_frames_received);
      m.state.store(bus_state_after(frame, m.state.load(std::memory_order_relaxed)),
                    std::memory_order_relaxed);
    } else {
      m.note_traffic();
    }
    return IoStatus::kOk;
  }
}

IoStatus SocketCanChannel::wait_readable(std::int64_t deadline_ns) noexcept {
  Impl& m = *impl_;
  for (;;) {
    const std::int64_t left = std::max<std::int64_t>(0, deadline_ns - m.now(CLOCK_MONOTONIC));
    const timespec timeout{.tv_sec = static_cast<time_t>(left / kNsPerSecond),
                           .tv_nsec = static_cast<long>(left % kNsPerSecond)};
    pollfd p{.fd = m.fd, .events = POLLIN, .revents = 0};
    const int r = m.api.ppoll(&p, 1, &timeout, nullptr);
    if (r < 0) {
      const int error = errno;
      if (error == EINTR) continue;
      return m.failed(error, IoStatus::kError);
    }
    if (r == 0) {
      if (left == 0 || m.now(CLOCK_MONOTONIC) >= deadline_ns) return IoStatus::kEmpty;
      continue;
    }
    if ((p.revents & POLLIN) != 0) return IoStatus::kOk;
    if ((p.revents & POLLNVAL) != 0) return m.failed(EBADF, IoStatus::kError);
    if ((p.revents & POLLERR) != 0) {
      // A socket error (the interface went down or away): fetching it clears it.
      int error = 0;
      socklen_t length = sizeof error;
      if (m.api.getsockopt(m.fd, SOL_SOCKET, SO_ERROR, &error, &length) != 0) error = errno;
      if (error == 0) continue;
      return m.failed(error, Impl::status_for(error));
    }
    if ((p.revents & POLLHUP) != 0) return m.failed(ENETDOWN, IoStatus::kDown);
  }
}

BusState SocketCanChannel::bus_state() const noexcept { return impl_->state.load(std::memory_order_relaxed); }

ChannelCounters SocketCanChannel::counters() const noexcept {
  const Impl& m = *impl_;
  ChannelCounters c;
  c.frames_sent = m.frames_sent.load(std::memory_order_relaxed);
  c.frames_received = m.frames_received.load(std::memory_order_relaxed);
  c.error_frames_received = m.error_frames_received.load(std::memory_order_relaxed);
  c.send_failures = m.send_failures.load(std::memory_order_relaxed);
  c.receive_overruns = m.receive_overruns.load(std::memory_order_relaxed);
  return c;
}

std::string_view SocketCanChannel::name() const noexcept { return impl_->name; }
int SocketCanChannel::last_errno() const noexcept {
  return impl_->last_errno.load(std::memory_order_relaxed);
}
std::uint64_t SocketCanChannel::tx_queue_full() const noexcept {
  return impl_->tx_queue_full.load(std::memory_order_relaxed);
}
std::int64_t SocketCanChannel::clock_offset_uncertainty_ns() const noexcept {
  return impl_->offset_uncertainty_ns.load(std::memory_order_relaxed);
}
void SocketCanChannel::set_bus_state(BusState state) noexcept {
  impl_->state.store(state, std::memory_order_relaxed);
}

}  // namespace softgrasp::can
