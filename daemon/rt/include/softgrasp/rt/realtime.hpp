#pragma once
// Realtime setup of the loop thread: SCHED_FIFO at a priority, CPU affinity,
// mlockall(MCL_CURRENT | MCL_FUTURE), a prefaulted stack and a 1 ns timer
// slack, under the cell's policy:
//   enforce      every requested step must succeed, else RealtimeError
//                (softgraspd then exits before READY=1: a controller that
//                silently runs without its timing guarantees is worse than
//                one that does not start);
//   best_effort  each failure is logged (spdlog warn) and reported, and the
//                daemon runs anyway (development machines, CI, containers).
// Call from the thread that will run the loop (scheduling and affinity are
// per thread; the memory lock is per process). Setup only; allocates.
//
// The system calls sit behind RealtimeSystem so the policy logic is tested
// with a fake (e.g. sched_setscheduler failing with EPERM).

#include <cstddef>
#include <string>

#include "softgrasp/core/error.hpp"
#include "softgrasp/rt/realtime_settings.hpp"

namespace softgrasp::rt {

/// `realtime.policy: enforce` and a realtime setting could not be applied
/// (a system failure: softgraspd exits with its own code for it).
class RealtimeError : public core::SystemError {
 public:
  using core::SystemError::SystemError;
};

/// The system calls apply_realtime makes, each returning 0 or an errno value.
class RealtimeSystem {
 public:
  virtual ~RealtimeSystem() = default;
  /// sched_setscheduler(0 = calling thread, SCHED_FIFO, priority).
  virtual int set_fifo_scheduler(int priority) = 0;
  /// SCHED_OTHER for the calling thread (priority 0 of a worker).
  virtual int set_other_scheduler() = 0;
  /// sched_setaffinity(calling thread, {cpu}).
  virtual int set_affinity(int cpu) = 0;
  /// mlockall(MCL_CURRENT | MCL_FUTURE).
  virtual int lock_memory() = 0;
  /// Touch `bytes` of the calling thread's stack so later growth never page-faults.
  virtual int prefault_stack(std::size_t bytes) = 0;
  /// prctl(PR_SET_TIMERSLACK, ns) for the calling thread.
  virtual int set_timer_slack(unsigned long ns) = 0;
};

/// The real system calls (Linux).
class LinuxRealtimeSystem final : public RealtimeSystem {
 public:
  int set_fifo_scheduler(int priority) override;
  int set_other_scheduler() override;
  int set_affinity(int cpu) override;
  int lock_memory() override;
  int prefault_stack(std::size_t bytes) override;
  int set_timer_slack(unsigned long ns) override;
};

enum class StepOutcome { kNotRequested, kApplied, kFailed };

struct StepResult {
  StepOutcome outcome = StepOutcome::kNotRequested;
  int error = 0;       ///< errno when kFailed
  std::string detail;  ///< human text, e.g. "SCHED_FIFO priority 80: Operation not permitted"
};

/// What apply_realtime did, step by step.
struct RealtimeReport {
  StepResult scheduler;    ///< SCHED_FIFO at `priority`
  StepResult affinity;     ///< pinned to `cpu` (kNotRequested when cpu = -1)
  StepResult memory_lock;  ///< mlockall (kNotRequested when mlockall = false)
  StepResult stack;        ///< stack prefault (requested whenever mlockall is)
  StepResult timer_slack;  ///< 1 ns timer slack (always requested)

  /// True when no requested step failed.
  [[nodiscard]] bool all_applied() const;
  /// One line, e.g. "SCHED_FIFO 80: applied; cpu 1: failed (Invalid argument); mlockall: applied; stack:
  /// applied".
  [[nodiscard]] std::string summary() const;
};

/// Timer slack of the loop thread [ns]. Linux's default (50 µs) lets a
/// SCHED_OTHER thread's absolute sleeps end up to 50 µs late on purpose;
/// SCHED_FIFO threads ignore it, but best_effort may have fallen back to
/// SCHED_OTHER.
inline constexpr unsigned long kTimerSlackNs = 1;

/// Stack prefaulted by apply_realtime [bytes] (the loop's deepest call chain
/// is far below this; glibc's default thread stack is 8 MiB).
inline constexpr std::size_t kStackPrefaultBytes = 256 * 1024;

/// Applies `settings` to the calling thread (and the process, for mlockall).
/// enforce: throws RealtimeError on the first failed step, naming it.
/// best_effort: logs each failure and returns the report.
RealtimeReport apply_realtime(const rt::RealtimeSettings& settings, RealtimeSystem& system);
RealtimeReport apply_realtime(const rt::RealtimeSettings& settings);

/// Scheduling for a worker thread at `priority` (SCHED_FIFO; 0: SCHED_OTHER),
/// e.g. the compliance refactorisation thread at realtime.factorization_priority.
/// Same policy handling as apply_realtime; affinity and memory are not touched.
StepResult apply_worker_priority(int priority, rt::RealtimePolicy policy, RealtimeSystem& system);
StepResult apply_worker_priority(int priority, rt::RealtimePolicy policy);

}  // namespace softgrasp::rt
