#pragma once
// softgrasp-arm as a process: the bus and its boot, the shm channels, the
// fixed-rate loop thread that runs ArmCycle once per SYNC, and the main
// thread that watches it (signals, sd_notify READY / WATCHDOG / STATUS,
// the log). docs/arm.md, "The process".
//
// Threads:
//   loop (rt::LoopRunner at can.sync_period_s, realtime from the config):
//     received frames → ArmCycle::step → frames sent, ArmState written;
//     nothing allocates, blocks or logs there; what the log needs goes
//     through a seqlock slot;
//   main: SIGTERM / SIGINT → the cycle's shutdown (quick stop, disable);
//     READY=1 once every drive is in Operation enabled; WATCHDOG=1 while the
//     loop ticks and the bus is not off; a log line per state change.

#include <atomic>
#include <cstdint>
#include <memory>

#include "softgrasp/arm/arm_config.hpp"
#include "softgrasp/rt/shutdown_signals.hpp"

namespace softgrasp::arm {

struct DriverOptions {
  double duration_s = 0.0;  ///< stop by itself after this long (0: until a signal) [s]
};

class ArmDriver {
 public:
  /// Opens the bus and boots every drive, then the shm channels (setup:
  /// throws core::InputError, core::SystemError, ipc::ChannelConflictError).
  ArmDriver(const ArmConfig& config, const DriverOptions& options);
  ~ArmDriver();
  ArmDriver(const ArmDriver&) = delete;
  ArmDriver& operator=(const ArmDriver&) = delete;

  /// Runs until a signal, --duration or a loop that stops; returns the exit code (0: a clean stop).
  int run(rt::ShutdownSignals& signals);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace softgrasp::arm
