#pragma once
// ControlCycle: one tick of softgraspd's control loop as a plain method,
// step(const CycleInputs&, CycleOutputs&): no clock reads, no I/O, no heap
// allocation, no exceptions. Construction (setup) allocates and throws.
//
// Per tick (docs/loop.md has the full description and the mode table):
//   1. take the newest compliance snapshot (asynchronous mode) or refresh it
//      in-cycle every n ticks (synchronous mode);
//   2. classify the inputs: observation fresh and young enough? arms fresh,
//      fault-free? overruns? command ring refusing commands?
//   3. act on a new command / goal / plan (a reply for every command);
//   4. safety faults (engaged modes: arm stale/absent/faulted, persistent
//      overruns, command ring full) → kFault and hold;
//   5. the mode's work: approach at bounded speed then close; manipulate:
//      feature estimate → the control law (libcontrol: the QP for Δδ_g with
//      step, displacement and workspace bounds, one common scale for speed /
//      displacement / predicted grasp force) → eq. 9 on the controller's
//      model → absolute gripper target;
//   6. a gripper command for every arm and the TissueState sample.
//
// The controller's model is the scene's (corotational for the shipped
// scenes), its fixed nodes, features at the given feature nodes (the camera's
// key point ids are their mesh node tags) and the grasp nodes of one plan.
// A plan naming other grasp nodes needs a new ControlCycle (built off the
// loop thread by the daemon, swapped in while holding).

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "softgrasp/config/cell_config.hpp"
#include "softgrasp/core/error.hpp"
#include "softgrasp/fem/scene.hpp"
#include "softgrasp/loop/compliance_updater.hpp"
#include "softgrasp/loop/cycle_io.hpp"
#include "softgrasp/loop/mode_machine.hpp"
#include "softgrasp/qp/settings.hpp"

namespace softgrasp::loop {

enum class ComplianceMode : std::uint8_t {
  /// Refactorise and recompute W/J in step() every `sync_every_ticks` ticks
  /// (tests, small meshes, low rates).
  kSynchronous,
  /// A ComplianceUpdater thread computes snapshots; step() takes the newest.
  kAsynchronous,
};

struct CycleConfig {
  double period_s = 0.002;  ///< loop period [s]: the motion bounds per tick come from it
  config::SafetyLimits safety;
  config::ControlSettings control;
  ComplianceMode compliance = ComplianceMode::kSynchronous;
  int sync_every_ticks = 1;            ///< synchronous mode: ticks between updates (≥ 1)
  double max_compliance_age_s = 0.5;   ///< older snapshot while manipulating → hold [s]
  double damping = 1e-3;               ///< ρ in the QP (dimensionless; control::Settings::damping)
  double approach_tolerance_m = 5e-4;  ///< arm within this of the grasp point → close [m]
  double grasp_timeout_s = 5.0;        ///< closing without kGrasped for this long → fault [s]
  ipc::Vec3 mesh_to_cell_m{};          ///< cell-frame position of the mesh origin (translation only) [m]
  qp::Settings qp{};
};

/// The cycle settings a cell config implies: period = 1 / loop_rate_hz,
/// safety and control as given, asynchronous compliance (what softgraspd
/// runs); the loop-only fields keep their defaults. Throws core::InputError
/// for a non-positive rate.
[[nodiscard]] CycleConfig cycle_config_from(const config::CellConfig& cell);

/// Which nodes the cycle's model uses (internal indices of the scene mesh).
struct CycleSetup {
  std::vector<fem::Index> grasp_nodes;    ///< one per arm (1..kMaxArms)
  std::vector<fem::Index> feature_nodes;  ///< empty: scene.feature_nodes
};

/// Cumulative counts (since construction) of what the safety layer did.
struct CycleCounters {
  std::uint64_t ticks = 0;
  std::uint64_t step_limited = 0, displacement_limited = 0, workspace_limited = 0, force_limited = 0;
  std::uint64_t hold_observation = 0, hold_compliance = 0;
  std::uint64_t compliance_swaps = 0, compliance_updates = 0;
  std::uint64_t commands_sent = 0;
  std::uint64_t qp_failures = 0;
};

class ControlCycle {
 public:
  /// Builds the controller's model (scene mesh, material and fixed nodes),
  /// the compliance engine, the control law and every buffer, and computes
  /// the first compliance snapshot at rest. Throws core::InputError (the
  /// message names the field and what was expected).
  ControlCycle(const fem::Scene& scene, const CycleSetup& setup, const CycleConfig& config);
  ~ControlCycle();
  ControlCycle(const ControlCycle&) = delete;
  ControlCycle& operator=(const ControlCycle&) = delete;

  /// One tick. noexcept, allocation-free.
  void step(const CycleInputs& in, CycleOutputs& out) noexcept;

  [[nodiscard]] Mode mode() const noexcept;
  [[nodiscard]] const CycleCounters& counters() const noexcept;
  [[nodiscard]] const CycleConfig& config() const noexcept;
  [[nodiscard]] int num_features() const noexcept;
  [[nodiscard]] int num_arms() const noexcept;
  /// Mesh node tags of the features (the key point ids) and of the grasps.
  [[nodiscard]] std::span<const std::uint32_t> feature_ids() const noexcept;
  [[nodiscard]] std::span<const std::uint32_t> grasp_ids() const noexcept;
  [[nodiscard]] std::span<const fem::Index> grasp_nodes() const noexcept;
  /// The grasp point of arm `a` at the model's current configuration, cell frame [m].
  [[nodiscard]] Eigen::Vector3d grasp_point_cell(int a) const noexcept;
  /// Controller model state (eq. 9 propagated), mesh frame [m].
  [[nodiscard]] const Eigen::Matrix3Xd& model_positions() const noexcept;
  /// Δλ_g accumulated by eq. 9 per arm: the grasp force the model predicts [N].
  [[nodiscard]] Eigen::Vector3d predicted_grasp_force(int a) const noexcept;
  /// Measured RMS feature error of the last frame [m] (-1 before the first).
  [[nodiscard]] double measured_rms_error() const noexcept;
  /// Serial of the snapshot in use (ComplianceSnapshot::serial).
  [[nodiscard]] std::uint64_t snapshot_serial() const noexcept;

  /// For the ComplianceUpdater (asynchronous mode). Allocates (setup).
  [[nodiscard]] ComplianceLink compliance_link();

 private:
  // The pieces (mode machine, safety gate, controller model, feature
  // estimator, control step, approach, progress, gripper commands) and the
  // orchestration of a tick: daemon/loop/src/cycle_impl.hpp.
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace softgrasp::loop
