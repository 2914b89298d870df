#pragma once
// The system calls under the SocketCAN channel, behind an interface so that
// unit tests run the channel against a fake kernel (queued frames, chosen
// errnos, a stepped clock) on machines without AF_CAN.
//
// Each member has the signature and the contract of the call it is named
// after: a negative result means failure with the reason in errno. The real
// implementation (system_socket_api()) forwards to libc and holds no state.
// Every member is noexcept and allocates nothing (if_nametoindex may, in
// libc: it is called at open only).

#include <poll.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/types.h>
#include <time.h>

#include <cstddef>

namespace softgrasp::can {

class SocketApi {
 public:
  SocketApi() = default;
  virtual ~SocketApi() = default;
  SocketApi(const SocketApi&) = delete;
  SocketApi& operator=(const SocketApi&) = delete;
  SocketApi(SocketApi&&) = delete;
  SocketApi& operator=(SocketApi&&) = delete;

  virtual int socket(int domain, int type, int protocol) noexcept = 0;
  virtual int setsockopt(int fd, int level, int name, const void* value, socklen_t length) noexcept = 0;
  /// Used for SO_ERROR only: what poll's POLLERR announced.
  virtual int getsockopt(int fd, int level, int name, void* value, socklen_t* length) noexcept = 0;
  virtual int bind(int fd, const sockaddr* address, socklen_t length) noexcept = 0;
  /// 0 if there is no such interface (errno ENODEV).
  virtual unsigned int if_nametoindex(const char* name) noexcept = 0;
  virtual ssize_t write(int fd, const void* data, std::size_t size) noexcept = 0;
  virtual ssize_t recvmsg(int fd, msghdr* message, int flags) noexcept = 0;
  virtual int ppoll(pollfd* fds, nfds_t count, const timespec* timeout, const sigset_t* mask) noexcept = 0;
  virtual int close(int fd) noexcept = 0;
  /// CLOCK_MONOTONIC for deadlines, both it and CLOCK_REALTIME for the
  /// receive time stamps (the kernel stamps frames on CLOCK_REALTIME).
  virtual int clock_gettime(clockid_t clock, timespec* time) noexcept = 0;
};

/// The process's real system calls (one stateless instance).
[[nodiscard]] SocketApi& system_socket_api() noexcept;

}  // namespace softgrasp::can
