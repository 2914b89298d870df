#pragma once
// The loop's time source and sleeper, behind an interface so the schedule
// and the runner are tested with a fake clock (no sleeping, no timing flakes).
// Times are CLOCK_MONOTONIC nanoseconds.

#include <cstdint>

namespace softgrasp::rt {

class Clock {
 public:
  virtual ~Clock() = default;
  /// Now [ns].
  [[nodiscard]] virtual std::int64_t now_ns() noexcept = 0;
  /// Sleeps until `deadline_ns` (absolute); returns at once if it has passed.
  virtual void sleep_until(std::int64_t deadline_ns) noexcept = 0;
};

/// clock_gettime / clock_nanosleep(TIMER_ABSTIME) on CLOCK_MONOTONIC.
/// Absolute deadlines: a late wake-up never shifts the following ones (no
/// drift), and EINTR simply resumes the same absolute sleep.
///
/// With `spin_ns` > 0 the thread sleeps only to `deadline − spin_ns` and
/// busy-waits on the clock for the rest. A timer wake-up costs what the
/// kernel and, on a VM, the hypervisor take to wake an idle CPU (on the
/// development VM: p50 ~60 µs, p99 ~170–270 µs under SCHED_FIFO); a thread
/// already running sees the deadline within a clock read. The price is up
/// to `spin_ns` of one CPU per period (docs/bench/loop-timing.md); it never
/// returns before the deadline.
class MonotonicClock final : public Clock {
 public:
  explicit MonotonicClock(std::int64_t spin_ns = 0) noexcept : spin_ns_(spin_ns > 0 ? spin_ns : 0) {}
  [[nodiscard]] std::int64_t now_ns() noexcept override;
  void sleep_until(std::int64_t deadline_ns) noexcept override;
  [[nodiscard]] std::int64_t spin_ns() const noexcept { return spin_ns_; }

 private:
  std::int64_t spin_ns_;
};

/// A clock that only moves when told to, for tests (of this library and of
/// the loop). sleep_until jumps to the deadline, plus an optional wake-up
/// delay that stands in for scheduling latency.
class ManualClock final : public Clock {
 public:
  explicit ManualClock(std::int64_t start_ns = 0) noexcept : now_(start_ns) {}
  [[nodiscard]] std::int64_t now_ns() noexcept override { return now_; }
  void sleep_until(std::int64_t deadline_ns) noexcept override {
    if (deadline_ns > now_) now_ = deadline_ns;
    now_ += wake_delay_ns_;
    ++sleeps_;
  }
  /// Moves time forward (e.g. a callback "working" for a while).
  void advance(std::int64_t ns) noexcept { now_ += ns; }
  /// Lateness added to every wake-up from now on [ns].
  void set_wake_delay(std::int64_t ns) noexcept { wake_delay_ns_ = ns; }
  [[nodiscard]] std::uint64_t sleeps() const noexcept { return sleeps_; }

 private:
  std::int64_t now_;
  std::int64_t wake_delay_ns_ = 0;
  std::uint64_t sleeps_ = 0;
};

}  // namespace softgrasp::rt
