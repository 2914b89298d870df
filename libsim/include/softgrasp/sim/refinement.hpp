#pragma once
// Refinement of a plan by closed-loop nonlinear simulation (NOTES.md: the
// linearised prediction can mis-rank candidates under large deformations):
// the best m entries of the plan's ranking (candidates for k = 1, pairs for
// k = 2) are each run through simulate_closed_loop and re-ranked by their
// terminal feature error. Both rankings are reported.

#include <Eigen/Core>
#include <functional>
#include <vector>

#include "softgrasp/core/error.hpp"
#include "softgrasp/fem/scene.hpp"
#include "softgrasp/planner/grasp_selection.hpp"
#include "softgrasp/planner/targets.hpp"
#include "softgrasp/sim/closed_loop.hpp"

namespace softgrasp::sim {

struct RefinementOptions {
  /// m: how many of the plan's best entries to simulate (≥ 1; capped at the
  /// ranking's size).
  int count = 5;
  ClosedLoopOptions loop{};
};

struct RefinedEntry {
  planner::RankedGrasp grasp;
  /// 0-based position in the plan's (linear) ranking.
  int selection_rank = 0;
  /// Terminal e_f and e_s of the closed-loop run (m²).
  double simulated_error = 0.0;
  double simulated_mean_error = 0.0;
  int steps = 0;
  LoopStop stop = LoopStop::kMaxSteps;
};

struct RefinedPlan {
  /// The simulated entries, best first by terminal e_f (a failed run ranks
  /// after every successful one).
  std::vector<RefinedEntry> entries;
  /// entries.front().grasp.
  planner::RankedGrasp chosen;
  double elapsed_ms = 0.0;
};

/// Called after each simulation with (done, total).
using RefinementProgress = std::function<void(int, int)>;

/// Throws core::InputError for count < 1 or an empty ranking, and whatever
/// simulate_closed_loop throws for bad input.
[[nodiscard]] RefinedPlan refine_plan(const fem::Scene& scene, const planner::FeatureTarget& target,
                                      const planner::GraspPlan& plan, const RefinementOptions& options = {},
                                      const Eigen::Matrix3Xd* target_cloud = nullptr,
                                      const RefinementProgress& progress = {});

}  // namespace softgrasp::sim
