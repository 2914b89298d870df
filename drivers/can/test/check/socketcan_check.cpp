#include "check/socketcan_check.hpp"

#include <cstdint>
#include <cstdio>
#include <cstring>
#include <string>
#include <thread>
#include <vector>

#include "check_traffic.hpp"
#include "softgrasp/can/error_frame.hpp"
#include "softgrasp/can/socketcan_channel.hpp"
#include "softgrasp/can/trace.hpp"
#include "softgrasp/can/virtual_bus.hpp"
#include "softgrasp/core/error.hpp"

namespace softgrasp::can::check {
namespace {

constexpr std::int64_t kMs = 1'000'000;
constexpr std::int64_t kSecond = 1'000 * kMs;

class Report {
 public:
  explicit Report(std::FILE* out) : out_(out) {}
  void check(bool ok, const std::string& what, const std::string& detail = "") {
    ++checks_;
    if (ok) return;
    ++failures_;
    std::fprintf(out_, "FAIL %s%s%s\n", what.c_str(), detail.empty() ? "" : ": ", detail.c_str());
  }
  /// Closes a group of checks: "ok" if none of them failed since the last group.
  void section(const char* what) {
    std::fprintf(out_, "%s %s\n", failures_ == section_failures_ ? "ok  " : "FAIL", what);
    section_failures_ = failures_;
  }
  [[nodiscard]] int failures() const { return failures_; }
  [[nodiscard]] int checks() const { return checks_; }

 private:
  int checks_ = 0;
  std::FILE* out_;
  int failures_ = 0;
  int section_failures_ = 0;
};

std::string status_text(IoStatus s) { return std::string(to_string(s)); }
std::string errno_of(const SocketCanChannel& c) {
  return c.last_errno() == 0 ? "" : std::string(" (") + std::strerror(c.last_errno()) + ")";
}

/// Waits up to a second for the next frame on `channel` and checks it is `expected`.
void expect_frame(Report& report, SocketCanChannel& channel, const CanFrame& expected) {
  const std::string what = std::string(channel.name()) + " receives " + frame_text(expected);
  const std::int64_t sent_ns = monotonic_now_ns();
  const IoStatus waited = channel.wait_readable(sent_ns + kSecond);
  if (waited != IoStatus::kOk) {
    report.check(false, what, "wait_readable: " + status_text(waited) + errno_of(channel));
    return;
  }
  CanFrame got;
  const IoStatus received = channel.receive(got);
  const std::int64_t now_ns = monotonic_now_ns();
  if (received != IoStatus::kOk) {
    report.check(false, what, "receive: " + status_text(received) + errno_of(channel));
    return;
  }
  report.check(same_bytes(got, expected), what, "got " + frame_text(got));
  report.check(got.time_ns > now_ns - kSecond && got.time_ns <= now_ns, what + ": time stamp",
               "kernel stamp " + std::to_string(got.time_ns) + " ns, monotonic now " +
                   std::to_string(now_ns) + " ns: expected within the last second");
}

/// Checks that nothing arrives on `channel` within 10 ms and that wait_readable returns at its deadline.
void expect_nothing(Report& report, SocketCanChannel& channel, const std::string& what,
                    std::int64_t tolerance_ns, std::int64_t late_tolerance_ns) {
  const std::int64_t deadline = monotonic_now_ns() + 10 * kMs;
  const IoStatus waited = channel.wait_readable(deadline);
  const std::int64_t returned = monotonic_now_ns();
  if (waited == IoStatus::kOk) {
    CanFrame got;
    const IoStatus r = channel.receive(got);
    report.check(
        false, what,
        r == IoStatus::kOk ? "received " + frame_text(got) : "wait_readable kOk, receive " + status_text(r));
    return;
  }
  report.check(waited == IoStatus::kEmpty, what, "wait_readable: " + status_text(waited) + errno_of(channel));
  const std::int64_t late = returned - deadline;
  report.check(late >= -tolerance_ns && late <= late_tolerance_ns,
               std::string(channel.name()) + ": wait_readable returns at its deadline",
               "returned " + std::to_string(late / 1000) + " us after it (tolerance " +
                   std::to_string(tolerance_ns / 1000) + " us early, " +
                   std::to_string(late_tolerance_ns / 1000) + " us late)");
}

}  // namespace

int run_socketcan_check(const std::string& interface, const CheckOptions& options, std::FILE* out) {
  Report report(out);
  const std::int64_t tolerance = options.deadline_tolerance_ns;
  const std::int64_t late_tolerance = options.late_tolerance_ns > 0 ? options.late_tolerance_ns : tolerance;
  SocketCanOptions filtered;
  filtered.filters = check_filters();
  SocketCanOptions injector;  // the open channel injects error frames (vcan passes them on)
  injector.send_error_frames = true;
  auto open = SocketCanChannel::open(interface, injector, *options.api);
  auto filter = SocketCanChannel::open(interface, filtered, *options.api);
  std::fprintf(out, "opened two channels on %s (time stamp offset uncertainty %lld ns)\n", interface.c_str(),
               static_cast<long long>(open->clock_offset_uncertainty_ns()));

  const std::vector<CanFrame> frames = check_frames();
  for (const CanFrame& f : frames) {
    const IoStatus s = filter->send(f);
    report.check(s == IoStatus::kOk, "filtered channel sends " + frame_text(f),
                 status_text(s) + errno_of(*filter));
    if (s == IoStatus::kOk) expect_frame(report, *open, f);
  }
  expect_nothing(report, *filter, "the filtered channel does not receive its own frames", tolerance,
                 late_tolerance);
  report.section("frames of every kind cross from the filtered to the open channel");

  std::size_t passed = 0;
  for (const CanFrame& f : frames) {
    const IoStatus s = open->send(f);
    report.check(s == IoStatus::kOk, "open channel sends " + frame_text(f), status_text(s) + errno_of(*open));
    if (s != IoStatus::kOk) continue;
    if (passes_check_filter(f)) {
      ++passed;
      expect_frame(report, *filter, f);
    } else {
      expect_nothing(report, *filter, "the filter holds back " + frame_text(f), tolerance, late_tolerance);
    }
  }
  expect_nothing(report, *open, "the open channel does not receive its own frames", tolerance,
                 late_tolerance);
  report.section("the receive filter passes and holds back what it should");

  {
    const std::int64_t start = monotonic_now_ns();
    std::thread sender([&open] {
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
      (void)open->send(wake_frame());
    });
    const IoStatus waited = filter->wait_readable(start + kSecond);
    const std::int64_t woke = monotonic_now_ns() - start;
    sender.join();
    report.check(waited == IoStatus::kOk, "wait_readable returns kOk when a frame arrives",
                 status_text(waited) + errno_of(*filter));
    report.check(woke >= 15 * kMs && woke < 500 * kMs, "wait_readable wakes when the frame arrives",
                 "woke after " + std::to_string(woke / 1000) + " us; the frame was sent after 20000 us");
    CanFrame got;
    report.check(filter->receive(got) == IoStatus::kOk && same_bytes(got, wake_frame()),
                 "the frame that woke it is the one sent");
    report.section("wait_readable: kEmpty at the deadline, kOk on arrival");
  }

  {
    const CanFrame bus_off = make_error_frame(error_class::kBusOff);
    const CanFrame restarted = make_error_frame(error_class::kRestarted);
    report.check(open->send(bus_off) == IoStatus::kOk, "open channel sends a bus-off error frame");
    expect_frame(report, *filter, bus_off);
    report.check(filter->bus_state() == BusState::kBusOff, "a bus-off error frame sets kBusOff",
                 std::string(to_string(filter->bus_state())));
    const IoStatus refused = filter->send(wake_frame());
    report.check(refused == IoStatus::kBusOff, "a bus-off channel refuses to send", status_text(refused));
    report.check(open->send(restarted) == IoStatus::kOk, "open channel sends a restarted error frame");
    expect_frame(report, *filter, restarted);
    report.check(filter->bus_state() == BusState::kErrorActive, "a restarted error frame sets kErrorActive",
                 std::string(to_string(filter->bus_state())));
    report.section("error frames drive the bus state");
  }

  const auto o = open->counters();
  const auto f = filter->counters();
  report.check(o.frames_sent == frames.size() + 3, "open channel: frames_sent",
               std::to_string(o.frames_sent) + ", expected " + std::to_string(frames.size() + 3));
  report.check(o.frames_received == frames.size(), "open channel: frames_received",
               std::to_string(o.frames_received) + ", expected " + std::to_string(frames.size()));
  report.check(f.frames_received == passed + 3, "filtered channel: frames_received",
               std::to_string(f.frames_received) + ", expected " + std::to_string(passed + 3));
  report.check(f.error_frames_received == 2, "filtered channel: error_frames_received",
               std::to_string(f.error_frames_received));
  report.check(f.send_failures == 1, "filtered channel: send_failures (the bus-off send)",
               std::to_string(f.send_failures));
  report.check(o.receive_overruns == 0 && f.receive_overruns == 0, "no receive overruns");
  report.section("counters");

  std::fprintf(out, "can_socketcan_check: %d checks, %d failed\n", report.checks(), report.failures());
  return report.failures() == 0 ? 0 : 1;
}

int check_candump_log(const std::filesystem::path& log, std::FILE* out) {
  const std::vector<CanFrame> frames = frames_of(read_trace_file(log));
  const std::string difference =
      trace_difference(expected_check_trace(), frames_matching(frames, is_check_traffic));
  if (difference.empty()) {
    std::fprintf(out, "ok   %s: %zu frames, the check's traffic as expected\n", log.c_str(), frames.size());
    return 0;
  }
  std::fprintf(out, "FAIL %s: the check's traffic differs: %s\n", log.c_str(), difference.c_str());
  return 1;
}

}  // namespace softgrasp::can::check
