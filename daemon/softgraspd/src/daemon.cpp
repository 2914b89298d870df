#include "daemon.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <exception>
#include <future>
#include <thread>

#include "exit_codes.hpp"
#include "shutdown_deadline.hpp"
#include "softgrasp/config/cell_config_loader.hpp"
#include "softgrasp/core/error.hpp"
#include "softgrasp/rt/clock.hpp"
#include "softgrasp/rt/realtime.hpp"
#include "softgrasp/rt/systemd_notifier.hpp"
#include "softgrasp/rt/watchdog_gate.hpp"

namespace softgrasp::daemon {
namespace {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

/// The tick handler when none is wired in: the loop runs empty.
class IdleTickHandler final : public rt::TickHandler {
 public:
  rt::TickAction on_tick(const rt::TickInfo&) noexcept override { return rt::TickAction::kContinue; }
};

/// Stops and joins the loop thread however run() is left (a throwing hook
/// must not leave a joinable std::thread behind, which would terminate).
class LoopThreadGuard {
 public:
  LoopThreadGuard(rt::LoopRunner& runner, std::thread& thread) : runner_(runner), thread_(thread) {}
  ~LoopThreadGuard() { stop(); }
  LoopThreadGuard(const LoopThreadGuard&) = delete;
  LoopThreadGuard& operator=(const LoopThreadGuard&) = delete;
  void stop() {
    if (thread_.joinable()) {
      runner_.request_stop();
      thread_.join();
    }
  }

 private:
  rt::LoopRunner& runner_;
  std::thread& thread_;
};

std::string us(std::int64_t ns) { return fmt::format("{:.1f}", static_cast<double>(ns) / 1000.0); }

void log_statistics(const rt::TimingSummary& s, double rate_hz) {
  spdlog::info("loop statistics at {} Hz: {} ticks, {} overruns ({} periods skipped, at most {} in a row)",
               rate_hz, s.ticks, s.overruns, s.missed_periods, s.max_consecutive_overruns);
  spdlog::info("  wake-up lateness [us]: p50 {} p99 {} p99.9 {} max {}", us(s.lateness.p50_ns),
               us(s.lateness.p99_ns), us(s.lateness.p999_ns), us(s.lateness.max_ns));
  spdlog::info("  execution time   [us]: p50 {} p99 {} p99.9 {} max {}", us(s.execution.p50_ns),
               us(s.execution.p99_ns), us(s.execution.p999_ns), us(s.execution.max_ns));
}

}  // namespace

Daemon::Daemon(DaemonOptions options) : options_(std::move(options)) {}
Daemon::~Daemon() = default;

void Daemon::setup() {
  config_ = config::load_cell_config(options_.config_path);
  spdlog::info("cell '{}' from {}: scene {}, {} Hz, realtime {}, spin before release {} us", config_.name,
               config_.source_file, config_.scene_file, config_.loop_rate_hz,
               config_.realtime.policy == rt::RealtimePolicy::kEnforce ? "enforce" : "best_effort",
               config_.realtime.spin_before_release_us);
  scene_ = std::make_unique<fem::Scene>(fem::load_scene(config_.scene_file));
  spdlog::info("scene '{}': {} nodes, {} tetrahedra, {} fixed, {} candidates, {} features", scene_->name,
               scene_->mesh.num_nodes(), scene_->mesh.num_tets(), scene_->fixed_nodes.size(),
               scene_->candidate_nodes.size(), scene_->feature_nodes.size());
}

int Daemon::run(rt::ShutdownSignals& signals) {
  IdleTickHandler idle;
  rt::TickHandler& handler = handler_ != nullptr ? *handler_ : idle;
  const double rate = config_.loop_rate_hz;
  rt::LoopRunnerOptions loop_options;
  loop_options.period_ns = static_cast<std::int64_t>(std::llround(1e9 / rate));
  loop_options.persistent_overrun_threshold = config_.safety.max_consecutive_overruns;
  if (options_.duration_s) {
    loop_options.max_ticks =
        std::max<std::uint64_t>(1, static_cast<std::uint64_t>(std::llround(*options_.duration_s * rate)));
  }
  rt::MonotonicClock clock(static_cast<std::int64_t>(config_.realtime.spin_before_release_us) * 1000);
  auto runner =
      std::make_unique<rt::LoopRunner>(clock, loop_options);  // ~140 KB of statistics: heap, not stack

  // The loop thread: realtime setup first (scheduling and affinity are per
  // thread), reported back through the promise, then the loop.
  std::promise<rt::RealtimeReport> setup_done;
  std::future<rt::RealtimeReport> setup_result = setup_done.get_future();
  // Set by the loop thread when run() returned (LoopProgress::running is not
  // usable for that: it only turns true once the thread entered run()).
  std::atomic<bool> loop_done{false};
  std::thread loop([&] {
    try {
      setup_done.set_value(rt::apply_realtime(config_.realtime));
    } catch (...) {
      setup_done.set_exception(std::current_exception());
      loop_done = true;
      return;
    }
    runner->run(handler);
    loop_done = true;
  });
  LoopThreadGuard guard(*runner, loop);
  try {
    (void)setup_result.get();
  } catch (const rt::RealtimeError& e) {
    spdlog::error("{}", e.what());
    fmt::print(stderr, "softgraspd: {}\n", e.what());
    return kExitRealtimeFailed;
  } catch (const std::exception& e) {
    spdlog::error("loop thread setup failed: {}", e.what());
    return kExitRuntimeError;
  }

  // READY=1 once the loop has ticked (it is really running, not just started).
  const auto first_tick_deadline = Clock::now() + 5s;
  while (runner->progress().ticks == 0 && !loop_done && Clock::now() < first_tick_deadline) {
    std::this_thread::sleep_for(1ms);
  }
  rt::SystemdNotifier notifier;
  const auto status_of = [&](const rt::LoopProgress& p) {
    return hooks_.status_text
               ? hooks_.status_text(p)
               : fmt::format("running at {} Hz: {} ticks, {} overruns", rate, p.ticks, p.overruns);
  };
  notifier.ready();
  notifier.status(status_of(runner->progress()));
  spdlog::info(
      "softgraspd ready: loop at {} Hz{}", rate,
      options_.duration_s ? fmt::format(", stopping after {} s", *options_.duration_s) : std::string());
  if (hooks_.on_ready) hooks_.on_ready();

  // Supervise: signals, watchdog, status. The gate is consulted once per pet
  // interval (it compares with its previous check).
  rt::WatchdogGate gate(config_.safety.max_consecutive_overruns);
  const auto pet_interval = notifier.pet_interval(1s);
  auto next_pet = Clock::now() + pet_interval;
  auto next_status = Clock::now() + 1s;
  int exit_code = kExitOk;
  while (true) {
    if (const auto sig = signals.wait_for(100ms)) {
      spdlog::info("received {}; stopping", *sig == SIGTERM ? "SIGTERM" : "SIGINT");
      break;
    }
    const rt::LoopProgress progress = runner->progress();
    if (loop_done) {
      if (options_.duration_s) {
        spdlog::info("loop ended after {} ticks", progress.ticks);
      } else {
        // Only a handler asking to stop ends the loop without --duration: not
        // a clean stop, so systemd restarts us (Restart=on-failure).
        spdlog::error("loop ended by itself after {} ticks", progress.ticks);
        exit_code = kExitRuntimeError;
      }
      break;
    }
    const auto now = Clock::now();
    if (now >= next_pet) {
      next_pet = now + pet_interval;
      if (gate.should_pet(progress)) {
        notifier.watchdog();
      } else if (notifier.watchdog_timeout()) {
        spdlog::warn("not petting the watchdog: loop at {} ticks, {} consecutive overruns", progress.ticks,
                     progress.consecutive_overruns);
      }
    }
    if (now >= next_status) {
      next_status = now + 1s;
      notifier.status(status_of(progress));
    }
  }

  // From here on nothing may keep the process alive: the loop thread's
  // join, the final hold, the DDS and planning threads' ends, and after
  // run() the destructors (dds_delete) all run under the deadline.
  if (options_.shutdown_timeout) arm_shutdown_deadline(*options_.shutdown_timeout, kExitRuntimeError);
  notifier.stopping();
  notifier.status("stopping");
  guard.stop();
  if (hooks_.on_shutdown) hooks_.on_shutdown();
  log_statistics(runner->statistics().summary(), rate);
  return exit_code;
}

}  // namespace softgrasp::daemon
