// PeriodicSchedule and LoopRunner against a ManualClock: lateness, execution
// time, overruns and the skip policy, persistent overruns, stopping, and no
// allocation per tick.

#include "softgrasp/rt/loop_runner.hpp"

#include <gtest/gtest.h>

#include <memory>
#include <thread>
#include <vector>

#include "softgrasp/rt/periodic_schedule.hpp"
#include "softgrasp/test_support/alloc_counter.hpp"

namespace softgrasp::rt {
namespace {

constexpr std::int64_t kPeriod = 1'000'000;  // 1 ms
constexpr std::int64_t kStart = 5'000'000'000;

TEST(PeriodicSchedule, OnTimeTicksAdvanceOnePeriod) {
  PeriodicSchedule s(kPeriod, kStart);
  EXPECT_EQ(s.deadline_ns(), kStart);
  const ScheduleAdvance a = s.advance(kStart + kPeriod);  // ended exactly at the next release
  EXPECT_FALSE(a.overrun);
  EXPECT_EQ(a.missed, 0u);
  EXPECT_EQ(s.index(), 1u);
  EXPECT_EQ(s.deadline_ns(), kStart + kPeriod);
}

TEST(PeriodicSchedule, OverrunSkipsToTheNextReleaseKeepingPhase) {
  PeriodicSchedule s(kPeriod, kStart);
  const ScheduleAdvance a = s.advance(kStart + kPeriod + 1);  // 1 ns late
  EXPECT_TRUE(a.overrun);
  EXPECT_EQ(a.missed, 1u);
  EXPECT_EQ(s.deadline_ns(), kStart + 2 * kPeriod);
  const ScheduleAdvance b = s.advance(kStart + 5 * kPeriod + kPeriod / 2);  // 3.5 periods late
  EXPECT_TRUE(b.overrun);
  EXPECT_EQ(b.missed, 3u);  // releases 3, 4, 5 skipped
  EXPECT_EQ(s.index(), 6u);
  EXPECT_EQ((s.deadline_ns() - kStart) % kPeriod, 0);  // phase kept
}

/// Works for `work[tick]` ns (0 past the end) on the fake clock, records what it saw.
class ScriptedHandler final : public TickHandler {
 public:
  ScriptedHandler(ManualClock& clock, std::vector<std::int64_t> work)
      : clock_(clock), work_(std::move(work)) {
    seen_.reserve(1000);
  }
  TickAction on_tick(const TickInfo& tick) noexcept override {
    if (seen_.size() < seen_.capacity()) seen_.push_back(tick);
    if (tick.tick < work_.size()) clock_.advance(work_[tick.tick]);
    return TickAction::kContinue;
  }
  [[nodiscard]] const std::vector<TickInfo>& seen() const { return seen_; }

 private:
  ManualClock& clock_;
  std::vector<std::int64_t> work_;
  std::vector<TickInfo> seen_;
};

TEST(LoopRunner, RecordsLatenessAndExecutionTime) {
  ManualClock clock(kStart);
  clock.set_wake_delay(7'000);                                             // every wake-up 7 µs late
  ScriptedHandler handler(clock, std::vector<std::int64_t>(10, 250'000));  // 250 µs of work
  auto runner = std::make_unique<LoopRunner>(clock, LoopRunnerOptions{.period_ns = kPeriod, .max_ticks = 10});
  runner->run(handler);

  ASSERT_EQ(handler.seen().size(), 10u);
  for (std::size_t i = 0; i < 10; ++i) {
    const TickInfo& t = handler.seen()[i];
    EXPECT_EQ(t.tick, i);
    EXPECT_EQ(t.period_index, i);
    EXPECT_EQ(t.deadline_ns,
              kStart + static_cast<std::int64_t>(i + 1) * kPeriod);  // first release one period in
    EXPECT_EQ(t.lateness_ns, 7'000);
    EXPECT_EQ(t.now_ns, t.deadline_ns + 7'000);
  }
  const TimingSummary s = runner->statistics().summary();
  EXPECT_EQ(s.ticks, 10u);
  EXPECT_EQ(s.overruns, 0u);
  EXPECT_EQ(s.lateness.max_ns, 7'000);
  EXPECT_EQ(s.lateness.p50_ns, 7'000);  // capped by the exact max
  EXPECT_EQ(s.execution.max_ns, 250'000);
  EXPECT_DOUBLE_EQ(s.execution.mean_ns, 250'000.0);
}

TEST(LoopRunner, OverrunsSkipReleasesAndAreCounted) {
  ManualClock clock(kStart);
  // tick 0: 2.5 periods of work (skips 2 releases), tick 1: fine,
  // ticks 2 and 3: just over one period each (1 skipped each), then fine.
  ScriptedHandler handler(clock, {2'500'000, 100'000, 1'100'000, 1'100'000, 100'000, 100'000});
  auto runner = std::make_unique<LoopRunner>(clock, LoopRunnerOptions{.period_ns = kPeriod, .max_ticks = 6});
  runner->run(handler);

  const auto& seen = handler.seen();
  ASSERT_EQ(seen.size(), 6u);
  EXPECT_EQ(seen[1].period_index, 3u);  // releases 1 and 2 skipped
  EXPECT_EQ(seen[1].missed_periods, 2u);
  EXPECT_EQ(seen[1].consecutive_overruns, 1u);
  EXPECT_EQ(seen[1].lateness_ns, 0);  // skipping means the next release is met on time
  EXPECT_EQ(seen[2].period_index, 4u);
  EXPECT_EQ(seen[2].consecutive_overruns, 0u);
  EXPECT_EQ(seen[3].period_index, 6u);
  EXPECT_EQ(seen[4].period_index, 8u);
  EXPECT_EQ(seen[4].consecutive_overruns, 2u);
  EXPECT_EQ(seen[4].total_overruns, 3u);
  EXPECT_EQ(seen[5].consecutive_overruns, 0u);
  for (const TickInfo& t : seen) EXPECT_EQ((t.deadline_ns - kStart) % kPeriod, 0);  // phase kept

  const TimingSummary s = runner->statistics().summary();
  EXPECT_EQ(s.overruns, 3u);
  EXPECT_EQ(s.missed_periods, 4u);
  EXPECT_EQ(s.max_consecutive_overruns, 2u);
  const LoopProgress p = runner->progress();
  EXPECT_EQ(p.ticks, 6u);
  EXPECT_EQ(p.overruns, 3u);
  EXPECT_EQ(p.consecutive_overruns, 0u);
  EXPECT_EQ(p.persistent_overrun_episodes, 0u);
  EXPECT_FALSE(p.running);
}

TEST(LoopRunner, PersistentOverrunsCountAsEpisodes) {
  ManualClock clock(kStart);
  std::vector<std::int64_t> work(8, 1'500'000);  // every tick overruns
  work.push_back(10'000);
  ScriptedHandler handler(clock, work);
  auto runner = std::make_unique<LoopRunner>(
      clock, LoopRunnerOptions{.period_ns = kPeriod, .persistent_overrun_threshold = 3, .max_ticks = 8});
  runner->run(handler);
  const LoopProgress p = runner->progress();
  EXPECT_EQ(p.consecutive_overruns, 8u);
  EXPECT_EQ(p.persistent_overrun_episodes, 1u);  // one episode, counted when it reached 3
}

TEST(LoopRunner, LateWakeUpPastTheNextReleaseIsAnOverrun) {
  ManualClock clock(kStart);
  clock.set_wake_delay(1'200'000);  // the thread got the CPU 1.2 periods late
  ScriptedHandler handler(clock, {10'000});
  auto runner = std::make_unique<LoopRunner>(clock, LoopRunnerOptions{.period_ns = kPeriod, .max_ticks = 1});
  runner->run(handler);
  const TimingSummary s = runner->statistics().summary();
  EXPECT_EQ(s.overruns, 1u);
  EXPECT_EQ(s.lateness.max_ns, 1'200'000);
}

TEST(LoopRunner, HandlerCanStopTheLoop) {
  ManualClock clock(kStart);
  FunctionTickHandler handler(
      [](const TickInfo& t) { return t.tick == 4 ? TickAction::kStop : TickAction::kContinue; });
  auto runner = std::make_unique<LoopRunner>(clock, LoopRunnerOptions{.period_ns = kPeriod});
  runner->run(handler);
  EXPECT_EQ(runner->progress().ticks, 5u);
}

TEST(LoopRunner, RequestStopFromAnotherThreadEndsTheLoop) {
  MonotonicClock clock;
  auto runner = std::make_unique<LoopRunner>(clock, LoopRunnerOptions{.period_ns = 1'000'000});
  FunctionTickHandler handler([](const TickInfo&) { return TickAction::kContinue; });
  std::thread loop([&] { runner->run(handler); });
  while (runner->progress().ticks < 3) std::this_thread::yield();
  runner->request_stop();
  loop.join();
  EXPECT_FALSE(runner->progress().running);
  EXPECT_GE(runner->statistics().ticks(), 3u);
}

// Sleeping to deadline − spin and busy-waiting the rest never returns before
// the deadline, whether the deadline is far, nearer than the spin, or past.
TEST(MonotonicClock, SpinBeforeReleaseNeverReturnsEarly) {
  MonotonicClock clock(300'000);
  EXPECT_EQ(clock.spin_ns(), 300'000);
  for (const std::int64_t ahead : {2'000'000, 1'000'000, 100'000, 0, -1'000'000}) {
    for (int i = 0; i < 5; ++i) {
      const std::int64_t deadline = clock.now_ns() + ahead;
      clock.sleep_until(deadline);
      EXPECT_GE(clock.now_ns(), deadline) << "ahead " << ahead;
    }
  }
  EXPECT_EQ(MonotonicClock(-5).spin_ns(), 0);
}

TEST(LoopRunner, WindowStatisticsReset) {
  ManualClock clock(kStart);
  FunctionTickHandler handler([](const TickInfo&) { return TickAction::kContinue; });
  auto runner = std::make_unique<LoopRunner>(clock, LoopRunnerOptions{.period_ns = kPeriod, .max_ticks = 5});
  runner->run(handler);
  EXPECT_EQ(runner->window_statistics().ticks(), 5u);
  runner->reset_window();
  EXPECT_EQ(runner->window_statistics().ticks(), 0u);
  EXPECT_EQ(runner->statistics().ticks(), 5u);
  const messages::LoopStatistics m = runner->statistics().to_message(1e-3, 123);
  EXPECT_EQ(m.steps, 5u);
  EXPECT_EQ(m.time_ns, 123);
  EXPECT_DOUBLE_EQ(m.period_s, 1e-3);
}

TEST(LoopRunner, HandlerSeesAndResetsTheWindow) {
  ManualClock clock(kStart);
  std::vector<std::uint64_t> window_ticks;
  window_ticks.reserve(16);
  FunctionTickHandler handler([&](const TickInfo& t) {
    window_ticks.push_back(t.window->ticks());
    if (t.tick == 3) t.window->reset();  // as a publisher would, once per stats period
    EXPECT_EQ(t.statistics->ticks(), t.tick);
    return TickAction::kContinue;
  });
  auto runner = std::make_unique<LoopRunner>(clock, LoopRunnerOptions{.period_ns = kPeriod, .max_ticks = 6});
  runner->run(handler);
  // A reset during tick 3 starts the new window with tick 3 itself (recorded after the handler).
  EXPECT_EQ(window_ticks, (std::vector<std::uint64_t>{0, 1, 2, 3, 1, 2}));
}

TEST(LoopRunner, TicksDoNotAllocate) {
  ManualClock clock(kStart);
  std::uint64_t calls = 0;
  FunctionTickHandler handler([&](const TickInfo& t) {
    ++calls;
    clock.advance(t.tick % 7 == 0 ? 1'500'000 : 100'000);  // some overruns too
    return TickAction::kContinue;
  });
  auto runner =
      std::make_unique<LoopRunner>(clock, LoopRunnerOptions{.period_ns = kPeriod, .max_ticks = 10'000});
  softgrasp::test_support::AllocationCounter counter;
  runner->run(handler);
  EXPECT_EQ(counter.allocations(), 0u);
  EXPECT_EQ(calls, 10'000u);
  EXPECT_GT(runner->statistics().overruns(), 0u);
}

}  // namespace
}  // namespace softgrasp::rt
