#include "arm_driver.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <array>
#include <chrono>
#include <cstring>
#include <thread>

#include "exit_codes.hpp"
#include "softgrasp/arm/arm_bus.hpp"
#include "softgrasp/arm/arm_cycle.hpp"
#include "softgrasp/ipc/latest_value_channel.hpp"
#include "softgrasp/ipc/payloads.hpp"
#include "softgrasp/ipc/ring_channel.hpp"
#include "softgrasp/ipc/segment_name.hpp"
#include "softgrasp/messages/in_process_queue.hpp"
#include "softgrasp/rt/clock.hpp"
#include "softgrasp/rt/loop_runner.hpp"
#include "softgrasp/rt/realtime.hpp"
#include "softgrasp/rt/systemd_notifier.hpp"

namespace softgrasp::arm {
namespace {

/// What the loop shows the main thread (trivially copyable: a seqlock slot).
struct LoopStatus {
  ipc::ArmState state;
  std::uint64_t frames_sent = 0;
  std::uint64_t send_failures = 0;
  std::uint64_t commands = 0;
  std::uint64_t state_changes = 0;
  can::BusState bus_state = can::BusState::kUnknown;
  bool shutdown_complete = false;
  std::array<char, 192> reason{};
};

constexpr std::size_t kMaxFramesPerCycle = 256;   // a SYNC's TPDOs are 14; the rest is headroom for bursts
constexpr std::size_t kMaxCommandsPerCycle = 64;  // the ring's capacity

std::string_view state_name(ipc::DriverState s) {
  switch (s) {
    case ipc::DriverState::kInitialising:
      return "initialising";
    case ipc::DriverState::kReady:
      return "ready";
    case ipc::DriverState::kMoving:
      return "moving";
    case ipc::DriverState::kHolding:
      return "holding";
    case ipc::DriverState::kQuickStopped:
      return "quick-stopped";
    case ipc::DriverState::kFault:
      return "fault";
  }
  return "unknown";
}

}  // namespace

struct ArmDriver::Impl {
  Impl(const ArmConfig& c, const DriverOptions& o)
      : config(c),
        options(o),
        bus(c),
        state_out(make_writer(c)),
        commands(make_reader(c)),
        clock(),
        runner(clock, rt::LoopRunnerOptions{.period_ns = period_ns(c)}) {}

  static ipc::WriterOptions make_writer(const ArmConfig& c) {
    ipc::WriterOptions w(ipc::segment_name(c.channels.cell, c.channels.arm_state));
    // A clean stop removes the segment (the daemon sees the arm absent); a
    // crash leaves it, and its heartbeat ages: the daemon sees it stale.
    w.unlink_on_close = true;
    return w;
  }
  static ipc::ReaderOptions make_reader(const ArmConfig& c) {
    ipc::ReaderOptions r(ipc::segment_name(c.channels.cell, c.channels.gripper_command));
    r.stale_after_ns = static_cast<std::int64_t>(c.command_timeout_s * 1e9);
    return r;
  }
  static std::int64_t period_ns(const ArmConfig& c) {
    return static_cast<std::int64_t>(c.can.sync_period_s * 1e9);
  }

  /// The loop thread's tick: read, step, write.
  rt::TickAction tick(const rt::TickInfo& t) noexcept {
    if (shutdown_requested.load(std::memory_order_relaxed) && !shutdown_begun) {
      cycle->begin_shutdown();
      shutdown_begun = true;
    }
    std::size_t n_frames = 0;
    can::CanChannel& channel = bus.channel();
    while (n_frames < frames.size() && channel.receive(frames[n_frames]) == can::IoStatus::kOk) ++n_frames;
    std::size_t n_commands = 0;
    while (n_commands < command_buffer.size()) {
      const ipc::ReadInfo r = commands.pop(command_buffer[n_commands]);
      if (!r.updated) break;
      ++n_commands;
    }
    CycleInputs in;
    in.now_ns = t.now_ns;
    in.frames = std::span<const can::CanFrame>(frames.data(), n_frames);
    in.commands = std::span<const ipc::GripperCommand>(command_buffer.data(), n_commands);
    in.command_generation = commands.generation();
    in.bus_state = channel.bus_state();
    CycleOutputs out;
    cycle->step(in, out);
    for (const can::CanFrame& f : out.frames) {
      if (channel.send(f) == can::IoStatus::kOk) {
        ++status.frames_sent;
      } else {
        ++status.send_failures;
      }
    }
    state_out.write(out.state);
    status.commands += n_commands;
    status.state = out.state;
    status.bus_state = in.bus_state;
    status.shutdown_complete = cycle->shutdown_complete();
    if (out.state_changed) {
      ++status.state_changes;
      const std::size_t len = std::min(out.reason.size(), status.reason.size() - 1);
      std::memcpy(status.reason.data(), out.reason.data(), len);
      status.reason[len] = '\0';
    }
    status_slot.write(status, t.now_ns);
    return cycle->shutdown_complete() ? rt::TickAction::kStop : rt::TickAction::kContinue;
  }

  ArmConfig config;
  DriverOptions options;
  ArmBus bus;
  ipc::LatestValueWriter<ipc::ArmState> state_out;
  ipc::RingReader<ipc::GripperCommand> commands;
  std::unique_ptr<ArmCycle> cycle;
  rt::MonotonicClock clock;
  rt::LoopRunner runner;
  std::array<can::CanFrame, kMaxFramesPerCycle> frames{};
  std::array<ipc::GripperCommand, kMaxCommandsPerCycle> command_buffer{};
  LoopStatus status;
  messages::InProcessSlot<LoopStatus> status_slot;
  std::atomic<bool> shutdown_requested{false};
  bool shutdown_begun = false;
  std::atomic<bool> realtime_failed{false};
  std::string realtime_error;
};

ArmDriver::ArmDriver(const ArmConfig& config, const DriverOptions& options)
    : impl_(std::make_unique<Impl>(config, options)) {
  const auto& c = impl_->config;
  spdlog::info("arm '{}' from {}: {} bus {}, SYNC {:g} ms, {} drives (joints {}..{}, gripper {}), cell '{}'",
               c.name, c.source_file, c.can.backend == CanBackend::kMock ? "mock" : "socketcan",
               impl_->bus.channel().name(), c.can.sync_period_s * 1e3, kJointCount + 1,
               c.drives.front().node_id, c.drives.back().node_id, c.gripper.node_id, c.channels.cell);
  const auto t0 = std::chrono::steady_clock::now();
  impl_->bus.boot();
  spdlog::info("booted {} drives in {:.0f} ms (NMT, CiA 402 check, PDO mapping, cyclic synchronous position)",
               kJointCount + 1,
               std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
  impl_->cycle = std::make_unique<ArmCycle>(impl_->config, impl_->clock.now_ns());
}

ArmDriver::~ArmDriver() = default;

int ArmDriver::run(rt::ShutdownSignals& signals) {
  Impl& d = *impl_;
  rt::SystemdNotifier notifier;
  rt::FunctionTickHandler handler([&d](const rt::TickInfo& t) { return d.tick(t); });
  std::thread loop([&d, &handler] {
    try {
      (void)rt::apply_realtime(d.config.realtime);
    } catch (const std::exception& e) {
      d.realtime_error = e.what();
      d.realtime_failed.store(true);
      return;
    }
    d.runner.run(handler);
  });

  const auto started = std::chrono::steady_clock::now();
  const auto pet = std::chrono::duration_cast<std::chrono::milliseconds>(
      notifier.pet_interval(std::chrono::milliseconds(200)));
  const auto poll = std::min(pet, std::chrono::milliseconds(50));
  std::uint64_t last_ticks = 0;
  std::uint64_t logged_changes = 0;
  bool ready_sent = false;
  bool shutdown_logged = false;
  auto last_pet = std::chrono::steady_clock::now();
  int exit_code = kExitOk;
  for (;;) {
    if (const auto sig = signals.wait_for(poll)) {
      if (!d.shutdown_requested.exchange(true)) {
        spdlog::info("signal {}: quick stop, then disabling the drives", *sig);
        notifier.stopping();
      }
    }
    if (d.options.duration_s > 0.0 && !d.shutdown_requested.load() &&
        std::chrono::steady_clock::now() - started > std::chrono::duration<double>(d.options.duration_s)) {
      spdlog::info("--duration {:g} s reached: quick stop, then disabling the drives", d.options.duration_s);
      d.shutdown_requested.store(true);
    }
    if (d.realtime_failed.load()) {
      spdlog::critical("realtime setup failed (realtime.policy: enforce): {}", d.realtime_error);
      exit_code = kExitRealtimeFailed;
      break;
    }
    LoopStatus s;
    if (d.status_slot.read(s)) {
      if (s.state_changes != logged_changes) {
        logged_changes = s.state_changes;
        const auto level =
            s.state.driver_state == ipc::DriverState::kFault ? spdlog::level::err : spdlog::level::info;
        spdlog::log(level, "{}: {} (fault bits 0x{:x})", state_name(s.state.driver_state), s.reason.data(),
                    s.state.fault_bits);
        notifier.status(fmt::format("{}: {}", state_name(s.state.driver_state), s.reason.data()));
      }
      if (!ready_sent && s.state.driver_state != ipc::DriverState::kInitialising &&
          s.state.driver_state != ipc::DriverState::kFault) {
        notifier.ready();
        ready_sent = true;
      }
      if (s.shutdown_complete && !shutdown_logged) {
        shutdown_logged = true;
        spdlog::info("drives disabled; {} frames sent, {} send failures, {} commands", s.frames_sent,
                     s.send_failures, s.commands);
      }
    }
    const rt::LoopProgress p = d.runner.progress();
    const auto now = std::chrono::steady_clock::now();
    if (now - last_pet >= pet) {
      // Alive: the loop ticked since the last pet and the bus is not off.
      if (p.ticks != last_ticks && s.bus_state != can::BusState::kBusOff) notifier.watchdog();
      last_ticks = p.ticks;
      last_pet = now;
    }
    if (!p.running && p.ticks > 0) break;  // the loop stopped (shutdown complete)
  }
  d.runner.request_stop();
  loop.join();
  const rt::TimingSummary t = d.runner.statistics().summary();
  spdlog::info(
      "loop: {} ticks at {:g} ms, {} overruns; wake-up lateness p50 {:.1f} / p99 {:.1f} / max {:.1f} us; "
      "execution p50 {:.1f} / p99 {:.1f} / max {:.1f} us",
      t.ticks, d.config.can.sync_period_s * 1e3, t.overruns, t.lateness.p50_ns * 1e-3,
      t.lateness.p99_ns * 1e-3, t.lateness.max_ns * 1e-3, t.execution.p50_ns * 1e-3,
      t.execution.p99_ns * 1e-3, t.execution.max_ns * 1e-3);
  return exit_code;
}

}  // namespace softgrasp::arm
