#include "softgrasp/rt/shutdown_signals.hpp"

#include <poll.h>
#include <pthread.h>
#include <signal.h>
#include <sys/signalfd.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "softgrasp/core/error.hpp"

namespace softgrasp::rt {
namespace {

sigset_t shutdown_set() {
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGTERM);
  sigaddset(&set, SIGINT);
  return set;
}

}  // namespace

ShutdownSignals::ShutdownSignals() {
  const sigset_t set = shutdown_set();
  if (const int rc = pthread_sigmask(SIG_BLOCK, &set, &old_mask_); rc != 0) {
    throw core::SystemError("pthread_sigmask(SIG_BLOCK, SIGTERM|SIGINT) failed: " + core::errno_text(rc), rc);
  }
  fd_ = signalfd(-1, &set, SFD_CLOEXEC | SFD_NONBLOCK);
  if (fd_ < 0) {
    const int err = errno;
    pthread_sigmask(SIG_SETMASK, &old_mask_, nullptr);
    throw core::SystemError("signalfd(SIGTERM|SIGINT) failed: " + core::errno_text(err), err);
  }
}

ShutdownSignals::~ShutdownSignals() {
  // Drain what is pending (else unblocking would deliver it with the default
  // action, i.e. terminate), then restore the mask.
  signalfd_siginfo info{};
  while (read(fd_, &info, sizeof(info)) == static_cast<ssize_t>(sizeof(info))) {
  }
  close(fd_);
  pthread_sigmask(SIG_SETMASK, &old_mask_, nullptr);
}

std::optional<int> ShutdownSignals::wait_for(std::chrono::milliseconds timeout) {
  pollfd p{fd_, POLLIN, 0};
  const int rc = poll(&p, 1, static_cast<int>(timeout.count()));
  if (rc <= 0) return std::nullopt;  // timeout, or EINTR (another signal): the caller waits again
  signalfd_siginfo info{};
  if (read(fd_, &info, sizeof(info)) != static_cast<ssize_t>(sizeof(info))) return std::nullopt;
  return static_cast<int>(info.ssi_signo);
}

}  // namespace softgrasp::rt
