#include "softgrasp/rt/realtime.hpp"

#include <fmt/format.h>
#include <pthread.h>
#include <sched.h>
#include <spdlog/spdlog.h>
#include <sys/mman.h>
#include <sys/prctl.h>

#include <cerrno>
#include <cstring>

#include "softgrasp/core/enum_names.hpp"
#include "softgrasp/core/error.hpp"

namespace softgrasp::rt {

std::optional<RealtimePolicy> parse_realtime_policy(std::string_view name) noexcept {
  return core::enum_from_name<RealtimePolicy>(kRealtimePolicyNames, name);
}

namespace {

std::string error_text(int error) { return std::strerror(error); }

/// Records one step's result; under enforce a failure throws.
void settle(StepResult& step, int error, std::string what, RealtimePolicy policy) {
  if (error == 0) {
    step = {StepOutcome::kApplied, 0, std::move(what)};
    spdlog::debug("realtime: {}: applied", step.detail);
    return;
  }
  step = {StepOutcome::kFailed, error, fmt::format("{}: {}", what, error_text(error))};
  if (policy == RealtimePolicy::kEnforce) {
    throw RealtimeError(fmt::format("realtime (policy enforce): {} failed: {}", what, error_text(error)));
  }
  spdlog::warn("realtime (best_effort): {} failed: {}; running without it", what, error_text(error));
}

/// Touches `bytes` of stack, one write per page through a volatile pointer so
/// the compiler keeps every write. The recursive call comes before the writes
/// (no tail call), so each level holds its own frame.
[[gnu::noinline]] void touch_stack(std::size_t bytes) {
  constexpr std::size_t kChunk = 16 * 1024;
  constexpr std::size_t kPage = 4096;
  unsigned char buffer[kChunk];
  if (bytes > kChunk) touch_stack(bytes - kChunk);
  volatile unsigned char* page = buffer;
  for (std::size_t i = 0; i < kChunk; i += kPage) page[i] = 0;
}

std::string describe(const StepResult& s, std::string_view name) {
  switch (s.outcome) {
    case StepOutcome::kNotRequested:
      return fmt::format("{}: not requested", name);
    case StepOutcome::kApplied:
      return fmt::format("{}: applied", s.detail);
    case StepOutcome::kFailed:
      return fmt::format("{} (failed)", s.detail);
  }
  return {};
}

}  // namespace

int LinuxRealtimeSystem::set_fifo_scheduler(int priority) {
  sched_param p{};
  p.sched_priority = priority;
  // pthread_setschedparam acts on the calling thread only (sched_setscheduler(0)
  // would too on Linux, but this says what is meant).
  return pthread_setschedparam(pthread_self(), SCHED_FIFO, &p);
}

int LinuxRealtimeSystem::set_other_scheduler() {
  sched_param p{};
  p.sched_priority = 0;
  return pthread_setschedparam(pthread_self(), SCHED_OTHER, &p);
}

int LinuxRealtimeSystem::set_affinity(int cpu) {
  if (cpu < 0 || cpu >= CPU_SETSIZE) return EINVAL;
  cpu_set_t set;
  CPU_ZERO(&set);
  CPU_SET(static_cast<std::size_t>(cpu), &set);
  return pthread_setaffinity_np(pthread_self(), sizeof(set), &set);
}

int LinuxRealtimeSystem::lock_memory() { return ::mlockall(MCL_CURRENT | MCL_FUTURE) == 0 ? 0 : errno; }

int LinuxRealtimeSystem::prefault_stack(std::size_t bytes) {
  touch_stack(bytes);
  return 0;
}

int LinuxRealtimeSystem::set_timer_slack(unsigned long ns) {
  return ::prctl(PR_SET_TIMERSLACK, ns, 0, 0, 0) == 0 ? 0 : errno;
}

bool RealtimeReport::all_applied() const {
  for (const StepResult* s : {&scheduler, &affinity, &memory_lock, &stack, &timer_slack}) {
    if (s->outcome == StepOutcome::kFailed) return false;
  }
  return true;
}

std::string RealtimeReport::summary() const {
  return fmt::format("{}; {}; {}; {}; {}", describe(scheduler, "SCHED_FIFO"),
                     describe(affinity, "cpu affinity"), describe(memory_lock, "mlockall"),
                     describe(stack, "stack prefault"), describe(timer_slack, "timer slack"));
}

RealtimeReport apply_realtime(const rt::RealtimeSettings& settings, RealtimeSystem& system) {
  RealtimeReport report;
  // Memory first: once locked, the pages the later steps touch are locked too.
  if (settings.mlockall) {
    settle(report.memory_lock, system.lock_memory(), "mlockall(MCL_CURRENT | MCL_FUTURE)", settings.policy);
    settle(report.stack, system.prefault_stack(kStackPrefaultBytes),
           fmt::format("stack prefault {} KiB", kStackPrefaultBytes / 1024), settings.policy);
  }
  if (settings.cpu >= 0) {
    settle(report.affinity, system.set_affinity(settings.cpu), fmt::format("cpu affinity {}", settings.cpu),
           settings.policy);
  }
  settle(report.timer_slack, system.set_timer_slack(kTimerSlackNs),
         fmt::format("timer slack {} ns", kTimerSlackNs), settings.policy);
  settle(report.scheduler, system.set_fifo_scheduler(settings.priority),
         fmt::format("SCHED_FIFO priority {}", settings.priority), settings.policy);
  spdlog::info("realtime: {}", report.summary());
  return report;
}

RealtimeReport apply_realtime(const rt::RealtimeSettings& settings) {
  LinuxRealtimeSystem system;
  return apply_realtime(settings, system);
}

StepResult apply_worker_priority(int priority, rt::RealtimePolicy policy, RealtimeSystem& system) {
  StepResult step;
  if (priority <= 0) {
    settle(step, system.set_other_scheduler(), "SCHED_OTHER (worker)", policy);
  } else {
    settle(step, system.set_fifo_scheduler(priority),
           fmt::format("SCHED_FIFO priority {} (worker)", priority), policy);
  }
  return step;
}

StepResult apply_worker_priority(int priority, rt::RealtimePolicy policy) {
  LinuxRealtimeSystem system;
  return apply_worker_priority(priority, policy, system);
}

}  // namespace softgrasp::rt
