#pragma once
// The model side of the loop: the controller's FEM configuration x (what the
// loop propagates by eq. 9 each tick) and a compliance snapshot computed at
// some configuration — W_fg, W_gg, W_gg⁻¹, J = W_fg W_gg⁻¹ (eq. 8) and the
// grasp response X = K⁻¹ H_gᵀ that eq. 9 needs — with the time and tick of
// the configuration it was computed at (so the loop can publish its age).
//
// The paper assumes W constant between two neighbouring steps (NOTES.md,
// "Specified": "K and therefore W change every step; W is assumed constant
// between two neighbouring steps"). The loop relies on exactly that when it
// uses a snapshot a few ticks older than its configuration: an asynchronous
// refactorisation (ComplianceUpdater) or an update every n ticks.
//
// ComplianceEngine computes snapshots: its own Workspace (positions, K, the
// CHOLMOD factor) and Compliance on the shared, immutable fem::Model. One
// engine per thread. compute() is allocation-free and never throws.

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "softgrasp/core/error.hpp"
#include "softgrasp/fem/compliance.hpp"
#include "softgrasp/fem/fem_model.hpp"
#include "softgrasp/fem/fem_step.hpp"
#include "softgrasp/fem/fem_workspace.hpp"

namespace softgrasp::loop {

/// The controller model's configuration as the loop publishes it.
struct ModelConfiguration {
  Eigen::Matrix3Xd positions;  ///< nodal positions x (m), mesh frame, 3 × num_nodes
  std::int64_t time_ns = 0;    ///< loop time of the tick that produced it [ns]
  std::uint64_t tick = 0;      ///< that tick's number
};

struct ComplianceSnapshot {
  Eigen::MatrixXd w_fg;             ///< W_fg (m/N), 3 n_f × 3 n_g
  Eigen::MatrixXd w_gg;             ///< W_gg (m/N), 3 n_g × 3 n_g
  Eigen::MatrixXd w_gg_inverse;     ///< W_gg⁻¹ (N/m): Δλ_g = W_gg⁻¹ Δδ_g
  Eigen::MatrixXd jacobian;         ///< J = W_fg W_gg⁻¹ (dimensionless), 3 n_f × 3 n_g
  Eigen::MatrixXd response_t;       ///< Xᵀ, X = K⁻¹ H_gᵀ (m/N): 3 n_g × num_dofs
  std::int64_t config_time_ns = 0;  ///< ModelConfiguration::time_ns it was computed at [ns]
  std::uint64_t config_tick = 0;
  std::uint64_t serial = 0;  ///< +1 per computed snapshot (per engine)
  bool valid = false;
};

class ComplianceEngine {
 public:
  /// Allocates its workspace and compliance for `features`/`grasps` on
  /// `model` (which must outlive it). Throws core::InputError for bad points.
  ComplianceEngine(const fem::Model& model, std::vector<fem::ConstraintPoint> features,
                   std::vector<fem::ConstraintPoint> grasps);
  ComplianceEngine(const ComplianceEngine&) = delete;
  ComplianceEngine& operator=(const ComplianceEngine&) = delete;

  /// Sizes a snapshot for this model (setup).
  void size(ComplianceSnapshot& snapshot) const;
  void size(ModelConfiguration& configuration) const;

  /// K(x) at `config.positions`, numeric refactorisation, W, J, X into
  /// `out` (sized by size()). Allocation-free; on failure `out.valid` is
  /// false and the failing stage's status is returned.
  [[nodiscard]] fem::StepStatus compute(const ModelConfiguration& config, ComplianceSnapshot& out) noexcept;

  [[nodiscard]] int num_features() const { return compliance_.num_features(); }
  [[nodiscard]] int num_grasps() const { return compliance_.num_grasps(); }
  [[nodiscard]] std::uint64_t computed() const { return serial_; }

 private:
  const fem::Model* model_;
  fem::Workspace workspace_;
  fem::Compliance compliance_;
  Eigen::VectorXd unit_, column_;
  std::uint64_t serial_ = 0;
};

}  // namespace softgrasp::loop
