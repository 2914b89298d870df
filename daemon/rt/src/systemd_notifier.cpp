#include "softgrasp/rt/systemd_notifier.hpp"

#include <spdlog/spdlog.h>
#include <systemd/sd-daemon.h>

#include <cstdlib>
#include <cstring>
#include <string>

namespace softgrasp::rt {

SystemdNotifier::SystemdNotifier() {
  const char* socket = std::getenv("NOTIFY_SOCKET");
  enabled_ = socket != nullptr && socket[0] != '\0';
  if (!enabled_) {
    spdlog::debug("systemd: NOTIFY_SOCKET not set; READY/STATUS/WATCHDOG notifications are no-ops");
    return;
  }
  std::uint64_t usec = 0;
  // > 0: watchdog on for this process (WATCHDOG_PID, if set, is ours).
  if (sd_watchdog_enabled(0, &usec) > 0 && usec > 0) {
    watchdog_ = std::chrono::microseconds(static_cast<std::int64_t>(usec));
    spdlog::debug("systemd: watchdog {} us, petting every {} us", usec, usec / 2);
  }
}

std::chrono::microseconds SystemdNotifier::pet_interval(std::chrono::microseconds fallback) const noexcept {
  return watchdog_ ? *watchdog_ / 2 : fallback;
}

bool SystemdNotifier::notify(std::string_view state) {
  if (!enabled_) return false;
  const std::string text(state);
  const int rc = sd_notify(0, text.c_str());
  if (rc < 0) {
    spdlog::warn("systemd: sd_notify('{}') failed: {}", text, std::strerror(-rc));
    return false;
  }
  return rc > 0;
}

bool SystemdNotifier::ready() { return notify("READY=1"); }
bool SystemdNotifier::status(std::string_view text) {
  return notify(std::string("STATUS=") + std::string(text));
}
bool SystemdNotifier::watchdog() { return notify("WATCHDOG=1"); }
bool SystemdNotifier::stopping() { return notify("STOPPING=1"); }

}  // namespace softgrasp::rt
