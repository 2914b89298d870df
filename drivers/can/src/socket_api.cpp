#include "softgrasp/can/socket_api.hpp"

#include <net/if.h>
#include <unistd.h>

namespace softgrasp::can {
namespace {

class SystemSocketApi final : public SocketApi {
 public:
  int socket(int domain, int type, int protocol) noexcept override {
    return ::socket(domain, type, protocol);
  }
  int setsockopt(int fd, int level, int name, const void* value, socklen_t length) noexcept override {
    return ::setsockopt(fd, level, name, value, length);
  }
  int getsockopt(int fd, int level, int name, void* value, socklen_t* length) noexcept override {
    return ::getsockopt(fd, level, name, value, length);
  }
  int bind(int fd, const sockaddr* address, socklen_t length) noexcept override {
    return ::bind(fd, address, length);
  }
  unsigned int if_nametoindex(const char* name) noexcept override { return ::if_nametoindex(name); }
  ssize_t write(int fd, const void* data, std::size_t size) noexcept override {
    return ::write(fd, data, size);
  }
  ssize_t recvmsg(int fd, msghdr* message, int flags) noexcept override {
    return ::recvmsg(fd, message, flags);
  }
  int ppoll(pollfd* fds, nfds_t count, const timespec* timeout, const sigset_t* mask) noexcept override {
    return ::ppoll(fds, count, timeout, mask);
  }
  int close(int fd) noexcept override { return ::close(fd); }
  int clock_gettime(clockid_t clock, timespec* time) noexcept override {
    return ::clock_gettime(clock, time);
  }
};

}  // namespace

SocketApi& system_socket_api() noexcept {
  static SystemSocketApi api;
  return api;
}

}  // namespace softgrasp::can
