// loop_timing_bench: the LoopRunner at fixed rates (default 100 Hz, 500 Hz,
// 1 kHz) with a synthetic workload (busy for --work-us per tick), printing
// execution time and wake-up lateness p50/p99/p99.9/max and overruns per
// rate. The figures go into docs/bench/loop-timing.md.
//
//   loop_timing_bench [--rates 100,500,1000] [--duration 60] [--work-us 100]
//                     [--realtime off|no_fifo|best_effort|enforce] [--priority 80] [--cpu -1] [--no-mlockall]
//                     [--spin-us 0]
//
// --realtime: off = a plain thread, nothing applied; no_fifo = best_effort as
// it runs where SCHED_FIFO is refused (unprivileged, containers): mlockall,
// stack prefault, 1 ns timer slack, SCHED_OTHER; best_effort / enforce =
// apply_realtime with that policy (SCHED_FIFO when permitted).

#include <fmt/format.h>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>
#include <sys/utsname.h>

#include <CLI/CLI.hpp>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <exception>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "softgrasp/core/error.hpp"
#include "softgrasp/rt/clock.hpp"
#include "softgrasp/rt/loop_runner.hpp"
#include "softgrasp/rt/realtime.hpp"

namespace {

using namespace softgrasp;

struct Options {
  std::vector<double> rates{100.0, 500.0, 1000.0};
  double duration_s = 60.0;
  double work_us = 100.0;
  std::string realtime = "best_effort";
  int priority = 80;
  int cpu = -1;
  bool no_mlockall = false;
  double spin_us = 0.0;
};

/// The real system calls, except that SCHED_FIFO is refused (EPERM).
class NoFifoSystem final : public rt::RealtimeSystem {
 public:
  int set_fifo_scheduler(int) override { return EPERM; }
  int set_other_scheduler() override { return real_.set_other_scheduler(); }
  int set_affinity(int cpu) override { return real_.set_affinity(cpu); }
  int lock_memory() override { return real_.lock_memory(); }
  int prefault_stack(std::size_t bytes) override { return real_.prefault_stack(bytes); }
  int set_timer_slack(unsigned long ns) override { return real_.set_timer_slack(ns); }

 private:
  rt::LinuxRealtimeSystem real_;
};

struct RateResult {
  double rate_hz = 0;
  rt::TimingSummary summary;
  std::string realtime;
};

std::string us(std::int64_t ns) { return fmt::format("{:.1f}", static_cast<double>(ns) / 1000.0); }

RateResult run_rate(const Options& o, double rate_hz) {
  RateResult result;
  result.rate_hz = rate_hz;
  rt::MonotonicClock clock(static_cast<std::int64_t>(o.spin_us * 1000.0));
  const auto period_ns = static_cast<std::int64_t>(std::llround(1e9 / rate_hz));
  const auto ticks = static_cast<std::uint64_t>(std::llround(o.duration_s * rate_hz));
  auto runner = std::make_unique<rt::LoopRunner>(
      clock, rt::LoopRunnerOptions{.period_ns = period_ns, .max_ticks = ticks});
  const auto work_ns = static_cast<std::int64_t>(o.work_us * 1000.0);
  rt::FunctionTickHandler handler([&](const rt::TickInfo& t) {
    // Busy for work_ns from the wake-up: a stand-in for the control cycle.
    while (clock.now_ns() - t.now_ns < work_ns) {
    }
    return rt::TickAction::kContinue;
  });
  std::string realtime = "off";
  std::string error;
  std::thread loop([&] {
    if (o.realtime != "off") {
      rt::RealtimeSettings s;
      s.policy = o.realtime == "enforce" ? rt::RealtimePolicy::kEnforce : rt::RealtimePolicy::kBestEffort;
      s.priority = o.priority;
      s.cpu = o.cpu;
      s.mlockall = !o.no_mlockall;
      try {
        if (o.realtime == "no_fifo") {
          NoFifoSystem system;
          realtime = rt::apply_realtime(s, system).summary();
        } else {
          realtime = rt::apply_realtime(s).summary();
        }
      } catch (const rt::RealtimeError& e) {
        error = e.what();
        return;
      }
    }
    runner->run(handler);
  });
  loop.join();
  if (!error.empty()) throw rt::RealtimeError(error);
  result.summary = runner->statistics().summary();
  result.realtime = realtime;
  return result;
}

int run(int argc, char** argv) {
  Options o;
  CLI::App app{"loop_timing_bench: LoopRunner timing at fixed rates with a synthetic busy workload"};
  app.add_option("--rates", o.rates, "Loop rates [Hz]")->delimiter(',')->capture_default_str();
  app.add_option("--duration", o.duration_s, "Seconds per rate")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--work-us", o.work_us, "Busy work per tick [us]")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  app.add_option("--realtime", o.realtime,
                 "off: plain thread; no_fifo: best_effort with SCHED_FIFO refused; best_effort / enforce: "
                 "apply_realtime first")
      ->check(CLI::IsMember({"off", "no_fifo", "best_effort", "enforce"}))
      ->capture_default_str();
  app.add_option("--priority", o.priority, "SCHED_FIFO priority")
      ->check(CLI::Range(1, 99))
      ->capture_default_str();
  app.add_option("--cpu", o.cpu, "CPU to pin the loop thread to (-1: not pinned)")->capture_default_str();
  app.add_flag("--no-mlockall", o.no_mlockall, "Do not mlockall");
  app.add_option("--spin-us", o.spin_us,
                 "Busy-wait this long before each release instead of sleeping to it (realtime."
                 "spin_before_release_us; 0: sleep)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  spdlog::set_default_logger(spdlog::stderr_color_mt("loop_timing_bench"));  // the table alone on stdout
  spdlog::set_level(spdlog::level::warn);

  utsname u{};
  uname(&u);
  fmt::print(
      "loop_timing_bench: {} {} ({}), {} CPUs; {:.0f} s per rate, work {:.0f} us/tick, realtime {}, spin "
      "{:.0f} "
      "us\n",
      u.sysname, u.release, u.machine, std::thread::hardware_concurrency(), o.duration_s, o.work_us,
      o.realtime, o.spin_us);
  fmt::print("{:>7} {:>7} {:>8} | {:>26} | {:>26} | {:>8} {:>6} {:>7}\n", "rate", "period", "ticks",
             "execution [us] p50/p99/p99.9/max", "lateness [us] p50/p99/p99.9/max", "overruns", "missed",
             "max run");
  int status = 0;
  for (const double rate : o.rates) {
    try {
      const RateResult r = run_rate(o, rate);
      const auto& s = r.summary;
      fmt::print("{:>5.0f}Hz {:>5.0f}us {:>8} | {:>26} | {:>26} | {:>8} {:>6} {:>7}\n", rate, 1e6 / rate,
                 s.ticks,
                 fmt::format("{} / {} / {} / {}", us(s.execution.p50_ns), us(s.execution.p99_ns),
                             us(s.execution.p999_ns), us(s.execution.max_ns)),
                 fmt::format("{} / {} / {} / {}", us(s.lateness.p50_ns), us(s.lateness.p99_ns),
                             us(s.lateness.p999_ns), us(s.lateness.max_ns)),
                 s.overruns, s.missed_periods, s.max_consecutive_overruns);
      if (rate == o.rates.back()) fmt::print("realtime: {}\n", r.realtime);
    } catch (const softgrasp::rt::RealtimeError& e) {
      fmt::print(stderr, "{:.0f} Hz: {}\n", rate, e.what());
      status = 3;
    }
  }
  return status;
}

}  // namespace

// A failure other than a realtime setting (the logger, a thread, memory)
// ends the run with a message and exit 1, not std::terminate's abort.
int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "loop_timing_bench: failed: %s\n", e.what());
  } catch (...) {
    std::fprintf(stderr, "loop_timing_bench: failed: unknown exception\n");
  }
  return 1;
}
