#pragma once
// ControllerModel: the controller's FEM state x and the compliance snapshot
// the control step uses (docs/loop.md, "Model side"). Synchronous: the
// snapshot is recomputed in the tick every n ticks; asynchronous: the newest
// one a ComplianceUpdater published is taken at the start of a tick, and
// every configuration x the model moves to is published for it. Eq. 9 moves
// x with the snapshot's X = K⁻¹ H_gᵀ. Allocation-free, noexcept after
// construction.

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <vector>

#include "softgrasp/fem/compliance.hpp"
#include "softgrasp/fem/fem_model.hpp"
#include "softgrasp/fem/fem_step.hpp"
#include "softgrasp/fem/scene.hpp"
#include "softgrasp/loop/compliance_snapshot.hpp"
#include "softgrasp/loop/compliance_updater.hpp"

namespace softgrasp::loop::detail {

class ControllerModel {
 public:
  /// The scene's mesh, material and fixed nodes, H_f at `features`, H_g at
  /// `grasps`; computes the first snapshot at rest. `asynchronous`: the
  /// snapshots come from a ComplianceUpdater (else: every
  /// `sync_every_ticks` refresh() calls). Throws core::InputError if the
  /// snapshot at rest fails.
  ControllerModel(const fem::Scene& scene, const std::vector<fem::ConstraintPoint>& features,
                  const std::vector<fem::ConstraintPoint>& grasps, bool asynchronous, int sync_every_ticks);
  ControllerModel(const ControllerModel&) = delete;
  ControllerModel& operator=(const ControllerModel&) = delete;

  /// Asynchronous mode: takes the newest published snapshot; true if it is new.
  bool take_newest() noexcept;
  /// Synchronous mode, every n-th call: recomputes the snapshot at x (sets
  /// `updated`). kOk when nothing was due; else the computation's status.
  [[nodiscard]] fem::StepStatus refresh(std::int64_t now_ns, std::uint64_t tick, bool& updated) noexcept;
  /// Eq. 9: x ← x + X Δλ_g with the snapshot in use, then (asynchronous)
  /// publishes x for the updater.
  void apply_force_increment(const Eigen::VectorXd& delta_lambda, std::int64_t now_ns,
                             std::uint64_t tick) noexcept;
  /// Back to rest; the snapshot is recomputed (synchronous) or asked for (asynchronous).
  void reset(std::int64_t now_ns, std::uint64_t tick) noexcept;

  [[nodiscard]] const ComplianceSnapshot& snapshot() const noexcept { return *snapshot_; }
  /// The snapshot is of the newest configuration published: current however old.
  [[nodiscard]] bool snapshot_current() const noexcept {
    return snapshot_->config_tick == last_published_config_tick_;
  }
  /// x, mesh frame [m].
  [[nodiscard]] const Eigen::Matrix3Xd& positions() const noexcept { return positions_; }
  [[nodiscard]] const fem::Model& model() const noexcept { return *model_; }

  /// For the ComplianceUpdater (asynchronous mode). Allocates (setup).
  [[nodiscard]] ComplianceLink link(const std::vector<fem::ConstraintPoint>& features,
                                    const std::vector<fem::ConstraintPoint>& grasps);

 private:
  void publish(std::int64_t now_ns, std::uint64_t tick) noexcept;

  bool asynchronous_;
  int sync_every_ticks_;
  std::unique_ptr<fem::Model> model_;
  std::unique_ptr<ComplianceEngine> engine_;
  ComplianceSnapshot sync_snapshot_;
  std::unique_ptr<ConfigurationExchange> configurations_;
  std::unique_ptr<SnapshotExchange> snapshots_;
  const ComplianceSnapshot* snapshot_ = nullptr;
  ModelConfiguration sync_config_;
  int ticks_since_update_ = 0;
  std::uint64_t last_published_config_tick_ = 0;  // tick of the newest configuration handed to the updater
  Eigen::Matrix3Xd positions_;                    // x (mesh frame)
  Eigen::VectorXd dx_;                            // eq. 9 increment, num_dofs
};

}  // namespace softgrasp::loop::detail
