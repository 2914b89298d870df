#pragma once
// sd_notify(3) for softgraspd (Type=notify units):
//   READY=1      once setup is done and the loop runs;
//   STATUS=...   human text shown by `systemctl status` (the mode);
//   WATCHDOG=1   only when the caller decided the loop is alive and on time
//                (WatchdogGate); pet at pet_interval() = WATCHDOG_USEC / 2;
//   STOPPING=1   when shutting down.
// Without NOTIFY_SOCKET (not started by systemd) every call is a no-op,
// logged once at debug level. Setup and supervisor thread only (not the
// loop thread: sd_notify makes a system call and formats text).

#include <chrono>
#include <optional>
#include <string_view>

namespace softgrasp::rt {

class SystemdNotifier {
 public:
  /// Reads NOTIFY_SOCKET and WATCHDOG_USEC / WATCHDOG_PID (sd_watchdog_enabled).
  SystemdNotifier();

  /// NOTIFY_SOCKET is set.
  [[nodiscard]] bool enabled() const noexcept { return enabled_; }
  /// WATCHDOG_USEC, when systemd expects pets from this process.
  [[nodiscard]] std::optional<std::chrono::microseconds> watchdog_timeout() const noexcept {
    return watchdog_;
  }
  /// Half the watchdog timeout; `fallback` when there is no watchdog.
  [[nodiscard]] std::chrono::microseconds pet_interval(std::chrono::microseconds fallback) const noexcept;

  /// Each returns true if the message was sent.
  bool ready();
  bool status(std::string_view text);
  bool watchdog();
  bool stopping();
  /// Any sd_notify state text (newline-separated assignments).
  bool notify(std::string_view state);

 private:
  bool enabled_ = false;
  std::optional<std::chrono::microseconds> watchdog_;
};

}  // namespace softgrasp::rt
