#pragma once
// The release times of a fixed-rate loop: release k at start + k·period
// (absolute, so a late tick never shifts the phase of the following ones).
//
// Overrun policy ("skip, keep phase, count"): a tick that ends after the
// next release has overrun. The loop does not run the missed releases late
// in a burst (which would feed the controller stale, back-to-back ticks);
// it skips to the first release at or after the tick's end, so the phase is
// kept, and counts the skipped releases. A tick that ends exactly at the next
// release has not overrun.

#include <cstdint>

namespace softgrasp::rt {

struct ScheduleAdvance {
  bool overrun = false;      ///< the tick ended after the next release
  std::uint64_t missed = 0;  ///< releases skipped (≥ 1 when overrun)
};

class PeriodicSchedule {
 public:
  /// Releases at start_ns + k·period_ns, k = 0, 1, ... (period_ns > 0).
  PeriodicSchedule(std::int64_t period_ns, std::int64_t start_ns) noexcept
      : period_ns_(period_ns), start_ns_(start_ns) {}

  [[nodiscard]] std::int64_t period_ns() const noexcept { return period_ns_; }
  /// Index k of the current release.
  [[nodiscard]] std::uint64_t index() const noexcept { return index_; }
  /// Time of the current release [ns].
  [[nodiscard]] std::int64_t deadline_ns() const noexcept {
    return start_ns_ + static_cast<std::int64_t>(index_) * period_ns_;
  }
  /// After the current tick ended at `end_ns`: moves to the first release
  /// after the current one that is at or after end_ns.
  ScheduleAdvance advance(std::int64_t end_ns) noexcept;

 private:
  std::int64_t period_ns_;
  std::int64_t start_ns_;
  std::uint64_t index_ = 0;
};

}  // namespace softgrasp::rt
