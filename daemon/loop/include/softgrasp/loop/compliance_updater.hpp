#pragma once
// ComplianceUpdater: the refactorisation off the loop thread. A worker
// thread (lower priority than the loop; the daemon sets its scheduling in
// `on_thread_start`) takes the newest model configuration the loop
// published, recomputes K, refactorises, computes W/J/X into the back buffer
// of a triple buffer and publishes it; the loop picks up the newest complete
// snapshot at its next tick without waiting (TripleBuffer: wait-free on
// both sides), and publishes its age (TissueState::compliance_age_s). The
// paper's assumption that W is constant between neighbouring steps
// (paper/NOTES.md) is what makes a snapshot a few ticks old usable.
//
//   ControlCycle cycle(scene, setup, config);     // config.compliance = kAsynchronous
//   ComplianceUpdater updater(cycle.compliance_link());
//   updater.start();                              // thread runs until stop()/destruction
//   ... loop: cycle.step(in, out) ...
//
// The updater must be destroyed (or stopped) before the cycle it serves.

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <thread>

#include "softgrasp/core/error.hpp"
#include "softgrasp/fem/fem_step.hpp"
#include "softgrasp/loop/compliance_snapshot.hpp"
#include "softgrasp/loop/triple_buffer.hpp"

namespace softgrasp::loop {

using ConfigurationExchange = TripleBuffer<ModelConfiguration>;
using SnapshotExchange = TripleBuffer<ComplianceSnapshot>;

/// What a cycle shares with its updater (ControlCycle::compliance_link()).
struct ComplianceLink {
  const fem::Model* model = nullptr;
  std::vector<fem::ConstraintPoint> features;
  std::vector<fem::ConstraintPoint> grasps;
  ConfigurationExchange* configurations = nullptr;  ///< loop writes, updater reads
  SnapshotExchange* snapshots = nullptr;            ///< updater writes, loop reads
};

struct UpdaterOptions {
  /// Run first on the worker thread (e.g. the daemon's SCHED_FIFO setup at
  /// RealtimeSettings::factorization_priority). May be empty.
  std::function<void()> on_thread_start;
  /// Poll interval when no new configuration is waiting [s]. The loop never
  /// signals (no syscall on the loop thread), the worker polls.
  double idle_sleep_s = 100e-6;
};

class ComplianceUpdater {
 public:
  /// Builds the worker's engine (allocates; throws core::InputError).
  explicit ComplianceUpdater(ComplianceLink link, UpdaterOptions options = {});
  ~ComplianceUpdater();
  ComplianceUpdater(const ComplianceUpdater&) = delete;
  ComplianceUpdater& operator=(const ComplianceUpdater&) = delete;

  void start();
  void stop() noexcept;

  /// One update on the calling thread if a new configuration is waiting
  /// (what the worker does in its loop; for tests without a thread). True
  /// if a snapshot was published.
  bool run_once() noexcept;

  [[nodiscard]] std::uint64_t published() const noexcept {
    return published_.load(std::memory_order_relaxed);
  }
  [[nodiscard]] std::uint64_t failures() const noexcept { return failures_.load(std::memory_order_relaxed); }
  [[nodiscard]] fem::StepStatus last_status() const noexcept {
    return last_status_.load(std::memory_order_relaxed);
  }

 private:
  void run_() noexcept;

  ComplianceLink link_;
  UpdaterOptions options_;
  std::unique_ptr<ComplianceEngine> engine_;
  std::thread thread_;
  std::atomic<bool> running_{false};
  std::atomic<std::uint64_t> published_{0};
  std::atomic<std::uint64_t> failures_{0};
  std::atomic<fem::StepStatus> last_status_{fem::StepStatus::kOk};
};

}  // namespace softgrasp::loop
