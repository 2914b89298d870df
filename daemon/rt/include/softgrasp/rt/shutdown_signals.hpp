#pragma once
// SIGTERM / SIGINT as something the main thread waits on, not an
// asynchronous handler: the constructor blocks both signals in the calling
// thread and opens a signalfd for them. Construct it in main() before any
// other thread starts: threads inherit the mask, so no thread (the loop
// thread least of all) is ever interrupted, and the signals queue on the fd
// until the main thread reads them.
//
//   rt::ShutdownSignals signals;          // first thing in main
//   ... start threads ...
//   while (!signals.wait_for(100ms)) { supervise(); }

#include <signal.h>

#include <chrono>
#include <optional>

namespace softgrasp::rt {

class ShutdownSignals {
 public:
  /// Blocks SIGTERM and SIGINT in the calling thread; throws core::SystemError
  /// if the signalfd cannot be created.
  ShutdownSignals();
  /// Discards signals still pending, restores the previous mask.
  ~ShutdownSignals();
  ShutdownSignals(const ShutdownSignals&) = delete;
  ShutdownSignals& operator=(const ShutdownSignals&) = delete;

  /// Waits up to `timeout` for SIGTERM or SIGINT; the signal number, or
  /// nothing on timeout.
  [[nodiscard]] std::optional<int> wait_for(std::chrono::milliseconds timeout);
  /// The signalfd (readable when a signal is pending), e.g. for poll().
  [[nodiscard]] int fd() const noexcept { return fd_; }

 private:
  int fd_ = -1;
  sigset_t old_mask_{};
};

}  // namespace softgrasp::rt
