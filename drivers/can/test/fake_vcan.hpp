#pragma once
// An in-process emulation of a vcan interface under any number of CAN_RAW
// sockets, for running can_socketcan_check's logic where the kernel has no
// AF_CAN. It follows the kernel's rules as net/can/af_can.c and raw.c state
// them: a written frame reaches every other bound socket (and the writer's
// own only with CAN_RAW_RECV_OWN_MSGS); data and remote frames pass a socket
// if any of its filters passes ((id & mask) == (filter id & mask), inverted
// with CAN_INV_FILTER; no CAN_RAW_FILTER set: everything passes); error
// frames pass if (class & error mask) != 0; every frame is stamped on
// CLOCK_REALTIME when it is queued. Real clocks, real waiting (ppoll sleeps
// on a condition variable), safe across threads.
//
// It is a second reading of the kernel's rules, not the kernel: the check
// itself runs on vcan0 in the test guest.

#include <linux/can.h>
#include <linux/can/raw.h>
#include <time.h>

#include <cerrno>
#include <chrono>
#include <condition_variable>
#include <cstring>
#include <deque>
#include <map>
#include <mutex>
#include <string>
#include <vector>

#include "softgrasp/can/socket_api.hpp"

namespace softgrasp::can::testing {

class FakeVcan final : public SocketApi {
 public:
  static constexpr unsigned int kIndex = 5;

  explicit FakeVcan(std::string name = "vcan0") : name_(std::move(name)) {}

  /// Test hook: the emulation ignores receive filters (to see the check catch it).
  bool ignore_filters = false;

  int socket(int domain, int type, int protocol) noexcept override {
    if (domain != PF_CAN || (type & 0xF) != SOCK_RAW || protocol != CAN_RAW) return fail(EPROTONOSUPPORT);
    std::lock_guard lock(mutex_);
    const int fd = next_fd_++;
    sockets_[fd];
    return fd;
  }
  int setsockopt(int fd, int level, int name, const void* value, socklen_t length) noexcept override {
    std::lock_guard lock(mutex_);
    Socket* s = find(fd);
    if (s == nullptr) return fail(EBADF);
    if (level == SOL_CAN_RAW && name == CAN_RAW_FILTER) {
      s->filters.assign(static_cast<const can_filter*>(value),
                        static_cast<const can_filter*>(value) + length / sizeof(can_filter));
    } else if (level == SOL_CAN_RAW && name == CAN_RAW_ERR_FILTER) {
      std::memcpy(&s->error_mask, value, sizeof s->error_mask);
    } else if (level == SOL_CAN_RAW && name == CAN_RAW_RECV_OWN_MSGS) {
      int v = 0;
      std::memcpy(&v, value, sizeof v);
      s->receive_own = v != 0;
    }
    return 0;
  }
  int getsockopt(int, int, int, void* value, socklen_t* length) noexcept override {
    std::memset(value, 0, *length);
    return 0;
  }
  int bind(int fd, const sockaddr* address, socklen_t) noexcept override {
    std::lock_guard lock(mutex_);
    Socket* s = find(fd);
    if (s == nullptr) return fail(EBADF);
    sockaddr_can a{};
    std::memcpy(&a, address, sizeof a);
    if (a.can_ifindex != static_cast<int>(kIndex)) return fail(ENODEV);
    s->bound = true;
    return 0;
  }
  unsigned int if_nametoindex(const char* name) noexcept override {
    if (name_ == name) return kIndex;
    errno = ENODEV;
    return 0;
  }
  ssize_t write(int fd, const void* data, std::size_t size) noexcept override {
    if (size != sizeof(can_frame)) return fail(EINVAL);
    can_frame frame;
    std::memcpy(&frame, data, sizeof frame);
    timespec stamp{};
    ::clock_gettime(CLOCK_REALTIME, &stamp);
    {
      std::lock_guard lock(mutex_);
      if (find(fd) == nullptr) return fail(EBADF);
      for (auto& [other_fd, s] : sockets_) {
        if (!s.bound || (other_fd == fd && !s.receive_own)) continue;
        if (passes(s, frame)) s.queue.push_back(Queued{frame, stamp});
      }
    }
    ready_.notify_all();
    return static_cast<ssize_t>(size);
  }
  ssize_t recvmsg(int fd, msghdr* message, int) noexcept override {
    std::lock_guard lock(mutex_);
    Socket* s = find(fd);
    if (s == nullptr) return fail(EBADF);
    if (s->queue.empty()) return fail(EAGAIN);
    const Queued q = s->queue.front();
    s->queue.pop_front();
    std::memcpy(message->msg_iov[0].iov_base, &q.frame, sizeof q.frame);
    auto* c = reinterpret_cast<cmsghdr*>(message->msg_control);
    c->cmsg_level = SOL_SOCKET;
    c->cmsg_type = SCM_TIMESTAMPNS;
    c->cmsg_len = CMSG_LEN(sizeof(timespec));
    std::memcpy(CMSG_DATA(c), &q.stamp, sizeof q.stamp);
    message->msg_controllen = CMSG_SPACE(sizeof(timespec));
    message->msg_flags = 0;
    return static_cast<ssize_t>(sizeof(can_frame));
  }
  int ppoll(pollfd* fds, nfds_t, const timespec* timeout, const sigset_t*) noexcept override {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(timeout->tv_sec) +
                          std::chrono::nanoseconds(timeout->tv_nsec);
    std::unique_lock lock(mutex_);
    Socket* s = find(fds[0].fd);
    if (s == nullptr) {
      fds[0].revents = POLLNVAL;
      return 1;
    }
    const bool readable = ready_.wait_until(lock, deadline, [&] { return !find(fds[0].fd)->queue.empty(); });
    fds[0].revents = readable ? POLLIN : 0;
    return readable ? 1 : 0;
  }
  int close(int fd) noexcept override {
    std::lock_guard lock(mutex_);
    sockets_.erase(fd);
    return 0;
  }
  int clock_gettime(clockid_t clock, timespec* time) noexcept override {
    return ::clock_gettime(clock, time);
  }

 private:
  struct Queued {
    can_frame frame;
    timespec stamp;
  };
  struct Socket {
    bool bound = false;
    bool receive_own = false;
    std::vector<can_filter> filters{can_filter{0, 0}};  // the kernel's default: pass all
    can_err_mask_t error_mask = 0;
    std::deque<Queued> queue;
  };

  bool passes(const Socket& s, const can_frame& frame) const {
    if ((frame.can_id & CAN_ERR_FLAG) != 0) return (frame.can_id & CAN_ERR_MASK & s.error_mask) != 0;
    if (ignore_filters) return true;
    for (const can_filter& f : s.filters) {
      const bool invert = (f.can_id & CAN_INV_FILTER) != 0;
      canid_t mask = f.can_mask;
      // af_can.c: a filter for standard frames only compares the 11 id bits and the flags.
      if ((mask & CAN_EFF_FLAG) != 0 && (f.can_id & CAN_EFF_FLAG) == 0) {
        mask &= CAN_SFF_MASK | CAN_EFF_FLAG | CAN_RTR_FLAG;
      }
      const canid_t id = f.can_id & mask & ~CAN_INV_FILTER;
      const bool match = (frame.can_id & mask) == id;
      if (match != invert) return true;
    }
    return false;
  }
  Socket* find(int fd) {
    const auto it = sockets_.find(fd);
    return it == sockets_.end() ? nullptr : &it->second;
  }
  static int fail(int error) noexcept {
    errno = error;
    return -1;
  }

  std::string name_;
  std::mutex mutex_;
  std::condition_variable ready_;
  std::map<int, Socket> sockets_;
  int next_fd_ = 100;
};

}  // namespace softgrasp::can::testing
