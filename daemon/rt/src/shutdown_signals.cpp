#include "softgrasp/rt/shutdown_signals.hpp"

#include <fcntl.h>
#include <poll.h>
#include <pthread.h>
#include <signal.h>
#include <sys/signalfd.h>
#include <unistd.h>

#include <atomic>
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

// The write end of the live instance's pipe, for the handler.
std::atomic<int> g_pipe_write{-1};

// Async-signal-safe: one write(2) of the signal number, errno preserved.
// A full pipe (a signal storm) drops the byte: one pending stop is enough.
extern "C" void on_shutdown_signal(int signo) {
  const int saved = errno;
  const int fd = g_pipe_write.load(std::memory_order_relaxed);
  if (fd >= 0) {
    const auto byte = static_cast<unsigned char>(signo);
    [[maybe_unused]] const ssize_t n = write(fd, &byte, 1);
  }
  errno = saved;
}

}  // namespace

ShutdownSignals::ShutdownSignals() {
  int pipe_fds[2];
  if (pipe2(pipe_fds, O_CLOEXEC | O_NONBLOCK) != 0) {
    const int err = errno;
    throw core::SystemError("pipe2 for SIGTERM|SIGINT failed: " + core::errno_text(err), err);
  }
  pipe_read_ = pipe_fds[0];
  pipe_write_ = pipe_fds[1];
  const sigset_t set = shutdown_set();
  if (const int rc = pthread_sigmask(SIG_BLOCK, &set, &old_mask_); rc != 0) {
    close(pipe_read_);
    close(pipe_write_);
    throw core::SystemError("pthread_sigmask(SIG_BLOCK, SIGTERM|SIGINT) failed: " + core::errno_text(rc), rc);
  }
  fd_ = signalfd(-1, &set, SFD_CLOEXEC | SFD_NONBLOCK);
  if (fd_ < 0) {
    const int err = errno;
    pthread_sigmask(SIG_SETMASK, &old_mask_, nullptr);
    close(pipe_read_);
    close(pipe_write_);
    throw core::SystemError("signalfd(SIGTERM|SIGINT) failed: " + core::errno_text(err), err);
  }
  g_pipe_write.store(pipe_write_, std::memory_order_relaxed);
  struct sigaction action {};
  action.sa_handler = on_shutdown_signal;
  sigfillset(&action.sa_mask);
  action.sa_flags = SA_RESTART;
  // Cannot fail for these two signals with a valid handler (EINVAL only for
  // SIGKILL/SIGSTOP or a bad number).
  sigaction(SIGTERM, &action, &old_term_);
  sigaction(SIGINT, &action, &old_int_);
}

ShutdownSignals::~ShutdownSignals() {
  // Drain what is pending (else unblocking would deliver it with the
  // previous action, by default: terminate), then restore mask and handlers.
  signalfd_siginfo info{};
  while (read(fd_, &info, sizeof(info)) == static_cast<ssize_t>(sizeof(info))) {
  }
  close(fd_);
  pthread_sigmask(SIG_SETMASK, &old_mask_, nullptr);
  sigaction(SIGTERM, &old_term_, nullptr);
  sigaction(SIGINT, &old_int_, nullptr);
  g_pipe_write.store(-1, std::memory_order_relaxed);
  close(pipe_read_);
  close(pipe_write_);
}

std::optional<int> ShutdownSignals::wait_for(std::chrono::milliseconds timeout) {
  pollfd p[2] = {{fd_, POLLIN, 0}, {pipe_read_, POLLIN, 0}};
  const int rc = poll(p, 2, static_cast<int>(timeout.count()));
  if (rc <= 0) return std::nullopt;  // timeout, or EINTR (another signal): the caller waits again
  if ((p[0].revents & POLLIN) != 0) {
    signalfd_siginfo info{};
    if (read(fd_, &info, sizeof(info)) == static_cast<ssize_t>(sizeof(info)))
      return static_cast<int>(info.ssi_signo);
  }
  unsigned char byte = 0;
  if ((p[1].revents & POLLIN) != 0 && read(pipe_read_, &byte, 1) == 1) return static_cast<int>(byte);
  return std::nullopt;
}

}  // namespace softgrasp::rt
