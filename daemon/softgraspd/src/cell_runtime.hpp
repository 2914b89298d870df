#pragma once
// CellRuntime: what softgraspd runs between Daemon::setup() and exit, wired
// from the cell config (docs/daemon.md, "Threads and wiring"):
//
//   loop thread (Daemon's LoopRunner) ── on_tick():
//     swap in a pending CycleBundle (only while idle/planned: holding)
//     LoopIo::read → ControlCycle::step → LoopIo::write (gripper command rings)
//     push TissueState / ModeTransition / CommandReply / LoopStatistics → DdsBridge
//     channels.wakeup.notify()
//   planning thread (non-RT, PlanningWorker): goals from the bridge's goal
//     slot → feature target → a new cycle for its features; "plan" requests
//     from the loop → grasp selection → GraspPlan published and a new cycle
//     for the chosen grasp nodes
//   DdsBridge's publisher and command threads; one ComplianceUpdater per cycle.
//
// Construction allocates and throws (setup); on_tick() does neither.

#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "cycle_bundle.hpp"
#include "softgrasp/config/cell_config.hpp"
#include "softgrasp/dds/bridge.hpp"
#include "softgrasp/dds/participant.hpp"
#include "softgrasp/fem/scene.hpp"
#include "softgrasp/ipc/latest_value_channel.hpp"
#include "softgrasp/ipc/ring_channel.hpp"
#include "softgrasp/loop/loop_io.hpp"
#include "softgrasp/rt/loop_runner.hpp"

namespace softgrasp::daemon {

class PlanningWorker;

/// What `softgraspd --check-config` checks beyond the cell file and the
/// scene: everything CellRuntime's constructor refuses as bad input, with
/// the same code, but without opening a shm channel, starting a thread or
/// sending anything: the arm/channel counts, each channel's segment name,
/// the DDS configuration (Cyclone parses it and sets the domain up, no
/// participant), and the initial control cycle built on the scene (the
/// control law's limits, the features). Throws core::InputError.
void check_cell_setup(const config::CellConfig& config, const fem::Scene& scene);

class CellRuntime final : public rt::TickHandler {
 public:
  /// Opens the shm channels (absent producers are fine: the readers report
  /// absent), creates the DDS participant and bridge, the initial cycle and
  /// the planning thread (not started). Throws on setup errors.
  CellRuntime(const config::CellConfig& config, const fem::Scene& scene);
  ~CellRuntime() override;
  CellRuntime(const CellRuntime&) = delete;
  CellRuntime& operator=(const CellRuntime&) = delete;

  /// Starts the bridge and the planning thread (before the loop runs).
  void start();
  /// After the loop thread was joined: a hold command to every arm, the
  /// final TissueState, then the bridge drains and stops; the planning
  /// thread is stopped.
  void shutdown();

  rt::TickAction on_tick(const rt::TickInfo& tick) noexcept override;

  /// The mode of the cycle in use (any thread).
  [[nodiscard]] messages::Mode mode() const noexcept {
    return static_cast<messages::Mode>(exchange_.mode.load(std::memory_order_relaxed));
  }
  /// STATUS= text.
  [[nodiscard]] std::string status_text(const rt::LoopProgress& progress) const;

 private:
  void maybe_swap_() noexcept;
  /// Health of the daemon, the camera and each arm (every stats period).
  void publish_health_(const rt::TickInfo& tick, std::uint64_t window_overruns) noexcept;

  const config::CellConfig& config_;
  const fem::Scene& scene_;
  double period_s_;
  std::int64_t stats_period_ns_;

  // shm channels
  std::unique_ptr<ipc::LatestValueReader<ipc::KeyPointObservation>> key_points_;
  std::vector<std::unique_ptr<ipc::LatestValueReader<ipc::ArmState>>> arm_states_;
  std::vector<std::unique_ptr<ipc::RingWriter<ipc::GripperCommand>>> gripper_commands_;

  // DDS
  std::unique_ptr<dds::Participant> participant_;
  std::unique_ptr<dds::BridgeChannels> channels_;
  std::unique_ptr<dds::DdsBridge> bridge_;

  // loop side
  std::unique_ptr<loop::LoopIo> io_;
  CycleExchange exchange_;
  CycleBundle* active_ = nullptr;  // loop thread (owned; deleted via exchange_.retired or at the end)
  loop::CycleInputs in_;
  loop::CycleOutputs out_;
  std::uint64_t command_seen_ = 0;
  std::int64_t next_stats_ns_ = 0;
  std::uint64_t overruns_at_last_stats_ = 0;
  std::uint64_t drops_at_last_stats_ = 0;  ///< LoopIo's dropped samples at the last Health
  std::atomic<std::uint64_t> swaps_{0};
  bool has_last_output_ = false;

  std::unique_ptr<PlanningWorker> planner_;
  bool started_ = false;
  bool shut_down_ = false;
};

}  // namespace softgrasp::daemon
