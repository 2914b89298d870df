#pragma once
// What a realtime loop thread asks of the system (rt::apply_realtime): the
// settings of softgraspd's `realtime:` section and of a driver process's.

#include <array>
#include <cstdint>
#include <optional>
#include <string_view>

namespace softgrasp::rt {

enum class RealtimePolicy : std::uint8_t {
  kEnforce,     ///< SCHED_FIFO, mlockall and affinity must succeed, else exit
  kBestEffort,  ///< try each, log what failed, run anyway
};

/// The names of RealtimePolicy in config files, in the enum's order.
inline constexpr std::array<std::string_view, 2> kRealtimePolicyNames{"enforce", "best_effort"};

/// "enforce" / "best_effort", or nullopt.
[[nodiscard]] std::optional<RealtimePolicy> parse_realtime_policy(std::string_view name) noexcept;

struct RealtimeSettings {
  RealtimePolicy policy = RealtimePolicy::kBestEffort;
  int priority = 80;     ///< SCHED_FIFO priority of the loop thread, 1..99
  int cpu = -1;          ///< CPU the loop thread is pinned to; -1: not pinned
  bool mlockall = true;  ///< lock current and future pages
  int factorization_priority =
      40;  ///< softgraspd: SCHED_FIFO priority of the refactorisation thread; 0: SCHED_OTHER
  /// Busy-wait this long before each release instead of sleeping to it
  /// (rt::MonotonicClock: timer wake-ups on a VM are slow); 0: sleep. Costs
  /// up to this much of the loop's CPU per period [µs].
  int spin_before_release_us = 0;
};

}  // namespace softgrasp::rt
