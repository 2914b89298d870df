// canopen_vcan_master: the CANopen master against canopen_sim_responder on a
// SocketCAN interface (the test guest's vcan0), and the check of a candump
// recording of that run (canopen_scenario.hpp says what each checks).
//
//   canopen_vcan_master [--interface vcan0] [--period-us 1000]
//   canopen_vcan_master --check-trace <candump -L log> [--period-us 1000] [--max-sync-gap-us N]
//
// Exit status: 0 every check passed, 1 a check failed (each printed as
// "FAIL ..."), 2 bad input (usage, no such interface, an unreadable log),
// 3 the system refused (a node did not boot, a socket call failed).

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <string>
#include <string_view>

#include "canopen_scenario.hpp"
#include "softgrasp/can/socketcan_channel.hpp"
#include "softgrasp/can/trace.hpp"
#include "softgrasp/core/error.hpp"

namespace {

using softgrasp::canopen_vcan::check_arm_trace;
using softgrasp::canopen_vcan::run_arm_scenario;

int usage() {
  std::fprintf(stderr,
               "usage: canopen_vcan_master [--interface vcan0] [--period-us 1000]\n"
               "       canopen_vcan_master --check-trace <candump -L log> [--period-us 1000] "
               "[--max-sync-gap-us N]\n");
  return 2;
}

int print_failures(const std::vector<std::string>& failures) {
  for (const std::string& f : failures) std::printf("FAIL %s\n", f.c_str());
  return failures.empty() ? 0 : 1;
}

/// The cycle sleeps to its start and then reads every frame that came (one
/// wake per cycle, as a real-time loop does), rather than waking for each frame.
void sleep_until(softgrasp::can::CanChannel& /*channel*/, std::int64_t deadline_ns) {
  const timespec ts{.tv_sec = deadline_ns / 1'000'000'000, .tv_nsec = deadline_ns % 1'000'000'000};
  while (::clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
  }
}

int run_master(const std::string& interface, std::int64_t period_ns) {
  softgrasp::can::SocketCanOptions options;
  options.receive_buffer_bytes = 1 << 20;  // the kernel caps it at net.core.rmem_max
  auto channel = softgrasp::can::SocketCanChannel::open(interface, options);
  softgrasp::canopen_vcan::ScenarioTiming timing;
  timing.clock = &softgrasp::can::monotonic_now_ns;
  timing.wait = &sleep_until;
  timing.period_ns = period_ns;
  const auto r = run_arm_scenario(*channel, timing, stdout);
  const auto c = channel->counters();
  std::printf(
      "cycle: %d cycles in %.3f s (%.3f s CPU; enabled after %d), latest cycle start %.1f us late, %d "
      "over half a period late, %d periods skipped; %llu node-cycles without a fresh TPDO1\n",
      r.cycles, r.cycle_seconds, r.cycle_cpu_seconds, r.enable_cycles,
      static_cast<double>(r.max_cycle_late_ns) / 1e3, r.late_cycles, r.skipped_cycles,
      static_cast<unsigned long long>(r.missed_feedback));
  std::printf("joint 1: from %d to %d counts (ramp %d), lag up to %d counts\n", r.joint1_start,
              r.joint1_actual_end, softgrasp::canopen_vcan::kRampCounts, r.joint1_max_lag);
  std::printf(
      "%s: %llu frames sent, %llu received, %llu send failures, %llu overruns\n", interface.c_str(),
      static_cast<unsigned long long>(c.frames_sent), static_cast<unsigned long long>(c.frames_received),
      static_cast<unsigned long long>(c.send_failures), static_cast<unsigned long long>(c.receive_overruns));
  const int status = print_failures(r.failures);
  std::printf("%s canopen_vcan_master on %s\n", status == 0 ? "ok  " : "FAIL", interface.c_str());
  return status;
}

int check_trace(const std::string& log, const softgrasp::canopen_vcan::TraceLimits& limits) {
  const auto frames = softgrasp::can::frames_of(softgrasp::can::read_trace_file(log));
  const auto r = check_arm_trace(frames, limits);
  std::printf("%s: %zu frames, %zu SYNCs, spacing mean %.1f us, p99 %.1f us, max %.1f us (limit %lld us)\n",
              log.c_str(), r.frames, r.syncs, r.mean_sync_gap_us, r.p99_sync_gap_us, r.max_sync_gap_us,
              static_cast<long long>(limits.max_sync_gap_ns / 1000));
  const int status = print_failures(r.failures);
  std::printf("%s %s: the boot, SYNCs, RPDOs, ramp and quick stop as expected\n",
              status == 0 ? "ok  " : "FAIL", log.c_str());
  return status;
}

}  // namespace

int main(int argc, char** argv) {
  std::string interface = "vcan0";
  std::string trace;
  softgrasp::canopen_vcan::TraceLimits limits;
  for (int i = 1; i < argc; ++i) {
    const std::string_view arg = argv[i];
    if (i + 1 >= argc) return usage();
    const std::string value = argv[++i];
    if (arg == "--interface") {
      interface = value;
    } else if (arg == "--check-trace") {
      trace = value;
    } else if (arg == "--max-sync-gap-us" || arg == "--period-us") {
      char* end = nullptr;
      const long us = std::strtol(value.c_str(), &end, 10);
      if (*end != '\0' || us <= 0) return usage();
      (arg == "--period-us" ? limits.period_ns : limits.max_sync_gap_ns) =
          static_cast<std::int64_t>(us) * 1000;
    } else {
      return usage();
    }
  }
  try {
    return trace.empty() ? run_master(interface, limits.period_ns) : check_trace(trace, limits);
  } catch (const softgrasp::core::InputError& e) {
    std::fprintf(stderr, "canopen_vcan_master: %s\n", e.what());
    return 2;
  } catch (const softgrasp::core::SystemError& e) {
    std::fprintf(stderr, "canopen_vcan_master: %s\n", e.what());
    return 3;
  }
}
