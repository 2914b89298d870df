#pragma once
// Runs a tick handler at a fixed rate on the calling thread (the loop
// thread): absolute-deadline sleeps on a Clock, the PeriodicSchedule overrun
// policy (skip missed releases, keep phase, count), and TimingStatistics of
// lateness and execution time. Nothing here allocates or throws after
// construction; the handler must not either.
//
//   rt::MonotonicClock clock;
//   rt::LoopRunner runner(clock, {.period_ns = 1'000'000});
//   rt::FunctionTickHandler handler([&](const rt::TickInfo& t) { ...; return rt::TickAction::kContinue; });
//   std::thread loop([&] { rt::apply_realtime(settings); runner.run(handler); });
//   ... runner.request_stop(); loop.join();
//
// Thread use: run(), statistics() and window_statistics() belong to the loop
// thread (read them elsewhere only after run() returned and the thread was
// joined); request_stop() and progress() may be called from any thread.

#include <atomic>
#include <cstdint>
#include <functional>

#include "softgrasp/rt/clock.hpp"
#include "softgrasp/rt/timing_statistics.hpp"

namespace softgrasp::rt {

/// What the handler learns about the tick it runs.
struct TickInfo {
  std::uint64_t tick = 0;          ///< 0, 1, 2, ...: ticks run so far
  std::uint64_t period_index = 0;  ///< release index k (tick + skipped releases)
  std::int64_t deadline_ns = 0;    ///< this tick's release time [ns]
  std::int64_t now_ns = 0;         ///< wake time [ns]
  std::int64_t lateness_ns = 0;    ///< now − deadline [ns]
  std::int64_t period_ns = 0;
  std::uint64_t missed_periods = 0;  ///< releases skipped right before this tick (previous tick overran)
  std::uint32_t consecutive_overruns = 0;  ///< overrunning ticks in a row just before this one
  std::uint64_t total_overruns = 0;
  /// The runner's statistics up to the previous tick (loop thread only):
  /// since start, and since the last window reset, which the handler may do
  /// itself (e.g. each time it publishes messages::LoopStatistics); the tick
  /// that resets is the first of the new window (it is recorded after the handler).
  const TimingStatistics* statistics = nullptr;
  TimingStatistics* window = nullptr;
};

enum class TickAction : std::uint8_t { kContinue, kStop };

/// The work done each tick (h-loop's ControlCycle behind it in softgraspd).
class TickHandler {
 public:
  virtual ~TickHandler() = default;
  virtual TickAction on_tick(const TickInfo& tick) noexcept = 0;
};

/// A TickHandler from a callable (set up once; calling a std::function does not allocate).
class FunctionTickHandler final : public TickHandler {
 public:
  explicit FunctionTickHandler(std::function<TickAction(const TickInfo&)> fn) : fn_(std::move(fn)) {}
  TickAction on_tick(const TickInfo& tick) noexcept override { return fn_(tick); }

 private:
  std::function<TickAction(const TickInfo&)> fn_;
};

struct LoopRunnerOptions {
  std::int64_t period_ns = 2'000'000;               ///< loop period [ns]
  std::uint32_t persistent_overrun_threshold = 10;  ///< this many overruns in a row is "persistent"
  std::uint64_t max_ticks = 0;                      ///< stop after this many ticks; 0: until stopped
};

/// Cross-thread view of the loop's liveness (WatchdogGate, STATUS=).
struct LoopProgress {
  std::uint64_t ticks = 0;
  std::uint64_t overruns = 0;
  std::uint32_t consecutive_overruns = 0;
  std::uint64_t persistent_overrun_episodes = 0;  ///< times consecutive overruns reached the threshold
  bool running = false;  ///< the loop thread is inside run() (false before it entered and after it left)
};

class LoopRunner {
 public:
  LoopRunner(Clock& clock, const LoopRunnerOptions& options) noexcept;
  LoopRunner(const LoopRunner&) = delete;
  LoopRunner& operator=(const LoopRunner&) = delete;

  /// Runs ticks until request_stop(), the handler returns kStop, or
  /// max_ticks. The first release is one period after the call.
  void run(TickHandler& handler) noexcept;
  /// Any thread: the loop ends at its next wake-up (within one period).
  void request_stop() noexcept { stop_.store(true, std::memory_order_relaxed); }
  [[nodiscard]] bool stop_requested() const noexcept { return stop_.load(std::memory_order_relaxed); }

  /// Any thread.
  [[nodiscard]] LoopProgress progress() const noexcept;

  /// Since run() started (loop thread, or after it was joined).
  [[nodiscard]] const TimingStatistics& statistics() const noexcept { return total_; }
  /// Since the last reset_window() (loop thread): e.g. one DDS stats period.
  [[nodiscard]] const TimingStatistics& window_statistics() const noexcept { return window_; }
  void reset_window() noexcept { window_.reset(); }
  // (The handler gets the same two through TickInfo::statistics / ::window.)

  [[nodiscard]] const LoopRunnerOptions& options() const noexcept { return options_; }

 private:
  Clock& clock_;
  LoopRunnerOptions options_;
  TimingStatistics total_;
  TimingStatistics window_;
  std::atomic<bool> stop_{false};
  std::atomic<bool> running_{false};
  std::atomic<std::uint64_t> ticks_{0};
  std::atomic<std::uint64_t> overruns_{0};
  std::atomic<std::uint32_t> consecutive_{0};
  std::atomic<std::uint64_t> episodes_{0};
};

}  // namespace softgrasp::rt
