#include "softgrasp/rt/loop_runner.hpp"

#include "softgrasp/rt/periodic_schedule.hpp"

namespace softgrasp::rt {

LoopRunner::LoopRunner(Clock& clock, const LoopRunnerOptions& options) noexcept
    : clock_(clock), options_(options) {
  if (options_.period_ns <= 0) options_.period_ns = 1;
  if (options_.persistent_overrun_threshold == 0) options_.persistent_overrun_threshold = 1;
}

LoopProgress LoopRunner::progress() const noexcept {
  return {ticks_.load(std::memory_order_acquire), overruns_.load(std::memory_order_relaxed),
          consecutive_.load(std::memory_order_relaxed), episodes_.load(std::memory_order_relaxed),
          running_.load(std::memory_order_relaxed)};
}

void LoopRunner::run(TickHandler& handler) noexcept {
  running_.store(true, std::memory_order_relaxed);
  PeriodicSchedule schedule(options_.period_ns, clock_.now_ns() + options_.period_ns);
  TickInfo info;
  info.period_ns = options_.period_ns;
  info.statistics = &total_;
  info.window = &window_;
  std::uint32_t consecutive = 0;
  std::uint64_t overruns = 0;
  std::uint64_t tick = 0;
  while (!stop_requested()) {
    const std::int64_t deadline = schedule.deadline_ns();
    clock_.sleep_until(deadline);
    const std::int64_t wake = clock_.now_ns();
    if (stop_requested()) break;

    info.tick = tick;
    info.period_index = schedule.index();
    info.deadline_ns = deadline;
    info.now_ns = wake;
    info.lateness_ns = wake - deadline;
    info.consecutive_overruns = consecutive;
    info.total_overruns = overruns;
    const TickAction action = handler.on_tick(info);
    const std::int64_t end = clock_.now_ns();

    const ScheduleAdvance adv = schedule.advance(end);
    total_.record(wake - deadline, end - wake, adv.overrun, adv.missed);
    window_.record(wake - deadline, end - wake, adv.overrun, adv.missed);
    if (adv.overrun) {
      ++overruns;
      ++consecutive;
      if (consecutive == options_.persistent_overrun_threshold) {
        episodes_.fetch_add(1, std::memory_order_relaxed);
      }
    } else {
      consecutive = 0;
    }
    info.missed_periods = adv.missed;
    overruns_.store(overruns, std::memory_order_relaxed);
    consecutive_.store(consecutive, std::memory_order_relaxed);
    ++tick;
    ticks_.store(tick, std::memory_order_release);
    if (action == TickAction::kStop) break;
    if (options_.max_ticks != 0 && tick >= options_.max_ticks) break;
  }
  running_.store(false, std::memory_order_relaxed);
}

}  // namespace softgrasp::rt
