#pragma once
// SIGTERM / SIGINT as something the main thread waits on, not an
// asynchronous handler: the constructor blocks both signals in the calling
// thread and opens a signalfd for them. Construct it in main() before any
// other thread starts: threads inherit the mask, so no thread (the loop
// thread least of all) is ever interrupted, and the signals queue on the fd
// until the main thread reads them.
//
// A thread that exists before main() (OpenBLAS, loaded with CHOLMOD, starts
// its workers from a library constructor) has neither signal blocked, and
// the kernel hands a process-directed SIGTERM to such a thread rather than
// let it queue: with the default disposition the whole process would die
// (exit by signal, no orderly stop). So the constructor also installs a
// handler for both; wherever it runs, it writes the signal number to a pipe
// that wait_for() polls beside the signalfd.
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
  /// Blocks SIGTERM and SIGINT in the calling thread and installs their
  /// handler; throws core::SystemError if the signalfd, the pipe or the
  /// handler cannot be set up. One instance at a time per process.
  ShutdownSignals();
  /// Discards signals still pending, restores the previous mask and handlers.
  ~ShutdownSignals();
  ShutdownSignals(const ShutdownSignals&) = delete;
  ShutdownSignals& operator=(const ShutdownSignals&) = delete;

  /// Waits up to `timeout` for SIGTERM or SIGINT; the signal number, or
  /// nothing on timeout.
  [[nodiscard]] std::optional<int> wait_for(std::chrono::milliseconds timeout);

 private:
  int fd_ = -1;         // signalfd: signals queued while every thread blocks them
  int pipe_read_ = -1;  // the handler's pipe: signals delivered to a thread that does not
  int pipe_write_ = -1;
  sigset_t old_mask_{};
  struct sigaction old_term_ {};  // restored by the destructor
  struct sigaction old_int_ {};
};

}  // namespace softgrasp::rt
