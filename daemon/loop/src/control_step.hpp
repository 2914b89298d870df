#pragma once
// ControlStep: the manipulating tick's control, the loop's use of the one
// control law (libcontrol, docs/loop.md "The control law"): the feature
// estimate gives e, the law gives Δδ_g and Δλ_g within every motion limit
// of the cell (step and speed, displacement from the grasp point, workspace
// box, predicted grasp force), eq. 9 moves the controller's model, and the
// setpoints move by Δδ_g. Allocation-free, noexcept after construction.

#include <Eigen/Core>
#include <cstdint>

#include "controller_model.hpp"
#include "feature_estimator.hpp"
#include "softgrasp/config/cell_config.hpp"
#include "softgrasp/control/control_law.hpp"
#include "softgrasp/loop/cycle_io.hpp"
#include "softgrasp/loop/mode_machine.hpp"
#include "softgrasp/qp/settings.hpp"

namespace softgrasp::loop::detail {

/// The law as the cell runs it: every limit on, ρ = `damping`.
[[nodiscard]] control::Settings law_settings(double damping, const qp::Settings& qp);
/// The cell's limits for the law; `step_bound_m`: per tick and arm,
/// min(max_step_m, max_gripper_speed_m_s × period) [m].
[[nodiscard]] control::Limits law_limits(const config::SafetyLimits& safety, double step_bound_m);

class ControlStep {
 public:
  /// Throws core::InputError for limits the law refuses.
  ControlStep(int num_features, int num_grasps, const control::Settings& settings,
              const control::Limits& limits);

  /// One step for the grasps in `grasp` (setpoints, travel and grasp force,
  /// cell frame); on success they and `model` have moved. False: the law
  /// failed (Event::kFault raised on `modes`, nothing moved).
  bool run(const FeatureEstimator& features, ControllerModel& model, control::GraspState& grasp,
           std::int64_t now_ns, std::uint64_t tick, ModeMachine& modes, CycleOutputs& out) noexcept;
  /// The model went back to rest: the QP starts cold.
  void reset() noexcept { law_.reset(); }

 private:
  control::ControlLaw law_;
  Eigen::VectorXd error_;  // δ_f^r − δ̂_f, 3 n_f (mesh frame) [m]
};

}  // namespace softgrasp::loop::detail
