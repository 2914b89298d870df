#pragma once
// A fake kernel under SocketCanChannel: one CAN_RAW socket, interfaces by
// name, frames queued with their control messages (time stamp, drop count),
// chosen errnos per call, and clocks the test steps. Everything it records
// goes into storage reserved up front, so a test can count the channel's
// allocations with the fake underneath.

#include <linux/can.h>
#include <linux/can/raw.h>

#include <cerrno>
#include <cstdint>
#include <cstring>
#include <optional>
#include <string>
#include <vector>

#include "softgrasp/can/socket_api.hpp"

namespace softgrasp::can::testing {

class FakeSocketApi final : public SocketApi {
 public:
  static constexpr int kFd = 7;
  static constexpr unsigned int kIndex = 3;
  static constexpr std::size_t kCapacity = 1024;

  /// One recvmsg result: a frame with its control messages, or an errno.
  struct Incoming {
    can_frame frame{};
    std::optional<timespec> stamp;
    std::optional<std::uint32_t> dropped;
    int error = 0;
    ssize_t size = CAN_MTU;
  };
  struct Option {
    int level = 0;
    int name = 0;
    std::vector<unsigned char> value;
  };

  FakeSocketApi() {
    written.reserve(kCapacity);
    incoming_.reserve(kCapacity);
    write_errors.reserve(kCapacity);
    poll_errors.reserve(kCapacity);
    options.reserve(16);
  }

  // --- what the test sets -----------------------------------------------
  std::string interface = "vcan0";  ///< the one interface that exists
  int socket_error = 0;             ///< socket() fails with this
  int index_error = ENODEV;         ///< if_nametoindex of another name fails with this
  int failing_option = -1;          ///< setsockopt of this option name fails ...
  int option_error = EINVAL;        ///< ... with this
  int bind_error = 0;
  std::vector<int> write_errors;   ///< errnos for the next writes, in order (0: success)
  ssize_t write_result = CAN_MTU;  ///< what a successful write returns
  std::vector<int> poll_errors;    ///< errnos for the next ppoll calls (0: no error)
  short poll_revents = 0;          ///< revents to report instead of the queue's POLLIN (0: none)
  int socket_pending_error = 0;    ///< what getsockopt(SO_ERROR) reports
  std::int64_t monotonic_ns = 5'000'000'000;
  std::int64_t realtime_minus_monotonic_ns = 1'700'000'000'000'000'000;
  std::int64_t monotonic_step_ns = 0;  ///< each CLOCK_MONOTONIC read advances by this

  void push(const can_frame& frame, std::optional<timespec> stamp = std::nullopt,
            std::optional<std::uint32_t> dropped = std::nullopt) {
    incoming_.push_back(Incoming{frame, stamp, dropped, 0, CAN_MTU});
  }
  void push_error(int error) { incoming_.push_back(Incoming{{}, std::nullopt, std::nullopt, error, -1}); }
  void push_raw(const Incoming& in) { incoming_.push_back(in); }
  [[nodiscard]] std::size_t pending() const { return incoming_.size() - head_; }

  /// CLOCK_REALTIME at monotonic time `monotonic` (what the kernel would stamp).
  [[nodiscard]] timespec realtime_at(std::int64_t monotonic) const {
    const std::int64_t t = monotonic + realtime_minus_monotonic_ns;
    return timespec{.tv_sec = t / 1'000'000'000, .tv_nsec = t % 1'000'000'000};
  }

  // --- what the fake records --------------------------------------------
  std::vector<can_frame> written;
  std::vector<Option> options;
  sockaddr_can bound{};
  int socket_domain = 0, socket_type = 0, socket_protocol = 0;
  int closed = 0;
  int writes = 0;
  int polls = 0;
  timespec last_poll_timeout{};
  int recvmsg_flags = 0;

  [[nodiscard]] const Option* option(int level, int name) const {
    for (const Option& o : options) {
      if (o.level == level && o.name == name) return &o;
    }
    return nullptr;
  }
  template <class T>
  [[nodiscard]] std::optional<T> option_value(int level, int name) const {
    const Option* o = option(level, name);
    if (o == nullptr || o->value.size() != sizeof(T)) return std::nullopt;
    T v;
    std::memcpy(&v, o->value.data(), sizeof v);
    return v;
  }

  // --- SocketApi --------------------------------------------------------
  int socket(int domain, int type, int protocol) noexcept override {
    socket_domain = domain;
    socket_type = type;
    socket_protocol = protocol;
    return fail_if(socket_error, kFd);
  }
  int setsockopt(int fd, int level, int name, const void* value, socklen_t length) noexcept override {
    if (fd != kFd) return fail_if(EBADF, 0);
    if (name == failing_option) return fail_if(option_error, 0);
    const auto* bytes = static_cast<const unsigned char*>(value);
    options.push_back(Option{level, name, std::vector<unsigned char>(bytes, bytes + length)});
    return 0;
  }
  int getsockopt(int fd, int level, int name, void* value, socklen_t* length) noexcept override {
    if (fd != kFd || level != SOL_SOCKET || name != SO_ERROR || *length < sizeof(int))
      return fail_if(EINVAL, 0);
    std::memcpy(value, &socket_pending_error, sizeof(int));
    *length = sizeof(int);
    socket_pending_error = 0;
    poll_revents = 0;
    return 0;
  }
  int bind(int fd, const sockaddr* address, socklen_t length) noexcept override {
    if (fd != kFd || length != sizeof(sockaddr_can)) return fail_if(EINVAL, 0);
    std::memcpy(&bound, address, sizeof bound);
    return fail_if(bind_error, 0);
  }
  unsigned int if_nametoindex(const char* name) noexcept override {
    if (interface == name) return kIndex;
    errno = index_error;
    return 0;
  }
  ssize_t write(int fd, const void* data, std::size_t size) noexcept override {
    ++writes;
    if (fd != kFd) return fail_if(EBADF, 0);
    if (!write_errors.empty()) {
      const int e = write_errors.front();
      write_errors.erase(write_errors.begin());
      if (e != 0) return fail_if(e, 0);
    }
    if (size == sizeof(can_frame) && written.size() < written.capacity()) {
      can_frame f;
      std::memcpy(&f, data, sizeof f);
      written.push_back(f);
    }
    return write_result;
  }
  ssize_t recvmsg(int fd, msghdr* message, int flags) noexcept override {
    recvmsg_flags = flags;
    if (fd != kFd) return fail_if(EBADF, 0);
    if (head_ == incoming_.size()) return fail_if(EAGAIN, 0);
    const Incoming in = incoming_[head_++];
    if (in.error != 0) return fail_if(in.error, 0);
    if (message->msg_iovlen < 1 || message->msg_iov[0].iov_len < sizeof(can_frame)) return fail_if(EFAULT, 0);
    std::memcpy(message->msg_iov[0].iov_base, &in.frame, sizeof in.frame);
    // A datagram longer than the buffer is cut to it and flagged, as raw_recvmsg does.
    const bool truncated = in.size > static_cast<ssize_t>(message->msg_iov[0].iov_len);
    // The control messages, laid out as the kernel's put_cmsg does.
    auto* base = static_cast<unsigned char*>(message->msg_control);
    const std::size_t capacity = message->msg_controllen;
    std::size_t used = 0;
    message->msg_flags = 0;
    const auto add = [&](int type, const void* data, std::size_t size) {
      if (base == nullptr || used + CMSG_SPACE(size) > capacity) {
        message->msg_flags |= MSG_CTRUNC;
        return;
      }
      auto* c = reinterpret_cast<cmsghdr*>(base + used);
      c->cmsg_level = SOL_SOCKET;
      c->cmsg_type = type;
      c->cmsg_len = CMSG_LEN(size);
      std::memcpy(CMSG_DATA(c), data, size);
      used += CMSG_SPACE(size);
    };
    if (in.stamp) add(SCM_TIMESTAMPNS, &*in.stamp, sizeof(timespec));
    if (in.dropped) add(SO_RXQ_OVFL, &*in.dropped, sizeof(std::uint32_t));
    message->msg_controllen = used;
    if (truncated) {
      message->msg_flags |= MSG_TRUNC;
      return static_cast<ssize_t>(message->msg_iov[0].iov_len);
    }
    return in.size;
  }
  int ppoll(pollfd* fds, nfds_t count, const timespec* timeout, const sigset_t*) noexcept override {
    ++polls;
    if (count != 1 || fds[0].fd != kFd || timeout == nullptr) return fail_if(EINVAL, 0);
    last_poll_timeout = *timeout;
    if (!poll_errors.empty()) {
      const int e = poll_errors.front();
      poll_errors.erase(poll_errors.begin());
      if (e != 0) return fail_if(e, 0);
    }
    if (poll_revents != 0) {
      fds[0].revents = poll_revents;
      return 1;
    }
    if (pending() > 0) {
      fds[0].revents = POLLIN;
      return 1;
    }
    // Nothing arrives: the call sleeps its whole timeout.
    monotonic_ns += static_cast<std::int64_t>(timeout->tv_sec) * 1'000'000'000 + timeout->tv_nsec;
    fds[0].revents = 0;
    return 0;
  }
  int close(int fd) noexcept override {
    if (fd == kFd) ++closed;
    return 0;
  }
  int clock_gettime(clockid_t clock, timespec* time) noexcept override {
    std::int64_t t = 0;
    if (clock == CLOCK_MONOTONIC) {
      t = monotonic_ns;
      monotonic_ns += monotonic_step_ns;
    } else if (clock == CLOCK_REALTIME) {
      t = monotonic_ns + realtime_minus_monotonic_ns;
    } else {
      return fail_if(EINVAL, 0);
    }
    time->tv_sec = t / 1'000'000'000;
    time->tv_nsec = t % 1'000'000'000;
    return 0;
  }

 private:
  static int fail_if(int error, int result) noexcept {
    if (error == 0) return result;
    errno = error;
    return -1;
  }

  std::vector<Incoming> incoming_;
  std::size_t head_ = 0;
};

/// A kernel frame from its parts (tests read better with the kernel's own struct).
inline can_frame kernel_frame(canid_t id, std::initializer_list<std::uint8_t> bytes) {
  can_frame f{};
  f.can_id = id;
  std::size_t i = 0;
  for (const std::uint8_t b : bytes) f.data[i++] = b;
  f.len = static_cast<std::uint8_t>(bytes.size());
  return f;
}

}  // namespace softgrasp::can::testing
