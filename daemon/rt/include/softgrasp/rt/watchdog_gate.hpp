#pragma once
// Decides whether the supervisor may pet the systemd watchdog (WATCHDOG=1):
// only if the loop is alive and on time, i.e. since the last check
//  - its tick counter advanced (the loop thread is not stuck), and
//  - no persistent overrun began (consecutive overruns did not reach the
//    threshold), and it is not in one now.
// A loop that is stuck or persistently late therefore stops petting, and
// systemd restarts the daemon after WatchdogSec. One missed pet is harmless:
// the supervisor pets at half the watchdog timeout.

#include <cstdint>

#include "softgrasp/rt/loop_runner.hpp"

namespace softgrasp::rt {

class WatchdogGate {
 public:
  /// `persistent_overrun_threshold`: as LoopRunnerOptions (safety.max_consecutive_overruns).
  explicit WatchdogGate(std::uint32_t persistent_overrun_threshold) noexcept
      : threshold_(persistent_overrun_threshold == 0 ? 1 : persistent_overrun_threshold) {}

  /// True if the watchdog may be petted now; remembers `now` for the next call.
  [[nodiscard]] bool should_pet(const LoopProgress& now) noexcept {
    const bool advanced = now.ticks > last_ticks_;
    const bool no_new_episode = now.persistent_overrun_episodes == last_episodes_;
    const bool on_time = now.consecutive_overruns < threshold_;
    last_ticks_ = now.ticks;
    last_episodes_ = now.persistent_overrun_episodes;
    return now.running && advanced && no_new_episode && on_time;
  }

 private:
  std::uint32_t threshold_;
  std::uint64_t last_ticks_ = 0;
  std::uint64_t last_episodes_ = 0;
};

}  // namespace softgrasp::rt
