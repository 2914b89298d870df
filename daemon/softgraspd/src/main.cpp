// softgraspd: the fixed-rate control daemon of one robot cell.
//   softgraspd --config cell.yaml [--check-config] [--duration S] [--log-level L]
// The only translation unit that includes CLI11. docs/daemon.md.

#include <fmt/format.h>
#include <signal.h>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cerrno>
#include <chrono>

#include "cell_runtime.hpp"
#include "daemon.hpp"
#include "escaped_exception.hpp"
#include "exit_codes.hpp"
#include "softgrasp/core/error.hpp"
#include "softgrasp/ipc/errors.hpp"
#include "softgrasp/rt/shutdown_signals.hpp"

namespace {

pid_t g_main_tid = 0;

/// A stop never takes longer than this (daemon::arm_shutdown_deadline):
/// below the unit's TimeoutStopSec=15s, so the journal gets our line and
/// exit code rather than systemd's SIGKILL; far above a normal stop (< 1 s).
constexpr std::chrono::seconds kShutdownTimeout{10};

/// A library may start a thread before main() (one with an empty signal mask
/// exists at startup: a BLAS/OpenMP pool); a process-directed SIGTERM could
/// land there and kill the process by the default action. This handler
/// only runs on such a thread (every other one blocks the signals): it
/// re-directs the signal to the main thread, whose signalfd takes it.
extern "C" void forward_to_main_thread(int sig) {
  const int saved = errno;
  (void)syscall(SYS_tgkill, getpid(), g_main_tid, sig);
  errno = saved;
}

/// Call inside a catch (...) during setup: prints the exception and returns
/// softgraspd's exit code for its branch (docs/daemon.md, "Exit codes"):
/// bad input (cell config, scene, channel names, DDS config) is
/// kExitBadConfig and a taken channel (a second daemon, a foreign file under
/// its name) kExitSetupConflict, which a restart cannot fix; anything else
/// kExitRuntimeError.
int report_setup_failure() noexcept {
  using namespace softgrasp;
  try {
    throw;
  } catch (const core::InputError& e) {
    fmt::print(stderr, "softgraspd: invalid configuration: {}\n", e.what());
    return daemon::kExitBadConfig;
  } catch (const ipc::ChannelConflictError& e) {
    fmt::print(stderr, "softgraspd: setup conflict: {}\n", e.what());
    return daemon::kExitSetupConflict;
  } catch (const std::exception& e) {
    fmt::print(stderr, "softgraspd: setup failed: {}\n", e.what());
    return daemon::kExitRuntimeError;
  } catch (...) {
    fmt::print(stderr, "softgraspd: setup failed: unknown exception\n");
    return daemon::kExitRuntimeError;
  }
}

void forward_stray_shutdown_signals() {
  g_main_tid = static_cast<pid_t>(syscall(SYS_gettid));
  struct sigaction sa {};
  sa.sa_handler = forward_to_main_thread;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = SA_RESTART;
  (void)sigaction(SIGTERM, &sa, nullptr);
  (void)sigaction(SIGINT, &sa, nullptr);
}

int run(int argc, char** argv) {
  using namespace softgrasp;
  // First, before any thread we start exists: every thread inherits the blocked mask.
  rt::ShutdownSignals signals;
  forward_stray_shutdown_signals();

  daemon::DaemonOptions options;
  bool check_only = false;
  std::string log_level = "info";
  double duration_s = 0.0;
  CLI::App app{"softgraspd: fixed-rate soft-tissue manipulation control daemon (docs/daemon.md)"};
  app.add_option("--config", options.config_path, "Cell config YAML (config/cells/*.yaml)")->required();
  app.add_flag("--check-config", check_only,
               "Validate the cell config and its scene, then exit (0 ok, 2 invalid)");
  app.add_option("--duration", duration_s, "Stop by itself after S seconds (tests, benchmarks)")
      ->check(CLI::PositiveNumber);
  app.add_option("--log-level", log_level, "trace, debug, info, warn, error or off")
      ->check(CLI::IsMember({"trace", "debug", "info", "warn", "error", "off"}))
      ->capture_default_str();
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? daemon::kExitOk : daemon::kExitUsage;
  }
  if (duration_s > 0.0) options.duration_s = duration_s;
  options.shutdown_timeout = kShutdownTimeout;

  // Logs on stderr (the journal under systemd); stdout stays for --check-config's verdict.
  spdlog::set_default_logger(spdlog::stderr_color_mt("softgraspd"));
  spdlog::set_level(spdlog::level::from_str(log_level));

  daemon::Daemon d(options);
  try {
    d.setup();
    if (check_only) daemon::check_cell_setup(d.config(), d.scene());
  } catch (...) {
    return report_setup_failure();
  }
  if (check_only) {
    fmt::print("{}: OK (cell '{}', scene '{}')\n", options.config_path, d.config().name, d.scene().name);
    return daemon::kExitOk;
  }

  // The cell: shm channels, DDS bridge, control cycle, planning thread.
  std::unique_ptr<daemon::CellRuntime> cell;
  try {
    cell = std::make_unique<daemon::CellRuntime>(d.config(), d.scene());
  } catch (...) {
    return report_setup_failure();
  }
  d.set_tick_handler(*cell);
  d.hooks().status_text = [&](const rt::LoopProgress& p) { return cell->status_text(p); };
  d.hooks().on_shutdown = [&] { cell->shutdown(); };
  try {
    cell->start();
    return d.run(signals);
  } catch (const std::exception& e) {
    spdlog::critical("softgraspd: {}", e.what());
    return daemon::kExitRuntimeError;
  }
}

}  // namespace

// The signal setup, the logger and the option parsing run outside run()'s
// own handlers, and a non-std exception may escape the run.
int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (...) {
    return softgrasp::daemon::report_escaped_exception();
  }
}
