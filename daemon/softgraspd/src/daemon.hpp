#pragma once
// softgraspd's process structure: the cell config and scene, the loop
// thread and the supervision around it. main() (main.cpp) is:
//
//   Daemon daemon(options);
//   daemon.setup();                          // config + scene; throws core::InputError on bad input
//   CellRuntime cell(daemon.config(), daemon.scene());  // shm, DDS bridge, cycle, planning thread
//   daemon.set_tick_handler(cell);           // runs on the loop thread
//   daemon.hooks().status_text = [&](const rt::LoopProgress& p) { return cell.status_text(p); };
//   daemon.hooks().on_shutdown = [&] { cell.shutdown(); };
//   cell.start();
//   return daemon.run(signals);
//
// run(): starts the loop thread (realtime settings applied there first), waits
// for its first tick, sends READY=1, then supervises on the main thread:
// waits for SIGTERM/SIGINT (ShutdownSignals), pets the systemd watchdog only
// when WatchdogGate says the loop is alive and on time, refreshes STATUS=,
// and ends when signalled, when --duration elapsed or when the loop stops.

#include <chrono>
#include <functional>
#include <memory>
#include <optional>
#include <string>

#include "softgrasp/config/cell_config.hpp"
#include "softgrasp/core/error.hpp"
#include "softgrasp/fem/scene.hpp"
#include "softgrasp/rt/loop_runner.hpp"
#include "softgrasp/rt/shutdown_signals.hpp"

namespace softgrasp::daemon {

struct DaemonOptions {
  std::string config_path;
  std::optional<double> duration_s;  ///< stop by itself after this long [s] (tests, benchmarks)
  /// Once the stop begins (signal, duration, loop ended), the process exits
  /// within this long whatever hangs (arm_shutdown_deadline); none: no limit.
  std::optional<std::chrono::milliseconds> shutdown_timeout;
};

/// Optional callbacks, all run on the main (supervisor) thread.
struct DaemonHooks {
  /// STATUS= text (e.g. the mode); default: rate, ticks and overruns.
  std::function<std::string(const rt::LoopProgress&)> status_text;
  /// After READY=1 was sent.
  std::function<void()> on_ready;
  /// After the loop thread stopped (command hold, publish the final state).
  std::function<void()> on_shutdown;
};

class Daemon {
 public:
  explicit Daemon(DaemonOptions options);
  ~Daemon();
  Daemon(const Daemon&) = delete;
  Daemon& operator=(const Daemon&) = delete;

  /// Loads and validates the cell config and its scene. Throws
  /// core::InputError or core::InputError (SceneError, MeshError).
  void setup();
  [[nodiscard]] const config::CellConfig& config() const { return config_; }
  [[nodiscard]] const fem::Scene& scene() const { return *scene_; }

  /// The per-tick work (default: nothing). Must outlive run(); noexcept, no allocation.
  void set_tick_handler(rt::TickHandler& handler) { handler_ = &handler; }
  [[nodiscard]] DaemonHooks& hooks() { return hooks_; }

  /// Runs until a shutdown signal, the duration, or the loop ending; returns
  /// the exit code (kExitOk, kExitRealtimeFailed, kExitRuntimeError).
  [[nodiscard]] int run(rt::ShutdownSignals& signals);

 private:
  DaemonOptions options_;
  config::CellConfig config_;
  std::unique_ptr<fem::Scene> scene_;
  rt::TickHandler* handler_ = nullptr;
  DaemonHooks hooks_;
};

}  // namespace softgrasp::daemon
