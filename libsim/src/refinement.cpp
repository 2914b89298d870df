#include "softgrasp/sim/refinement.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>

#include "softgrasp/core/error.hpp"

namespace softgrasp::sim {

RefinedPlan refine_plan(const fem::Scene& scene, const planner::FeatureTarget& target,
                        const planner::GraspPlan& plan, const RefinementOptions& options,
                        const Eigen::Matrix3Xd* target_cloud, const RefinementProgress& progress) {
  const auto t0 = std::chrono::steady_clock::now();
  if (options.count < 1)
    throw core::InputError(fmt::format("refine: expected M >= 1, got {}", options.count));
  if (plan.ranking.empty()) throw core::InputError("refine: the plan has an empty ranking");
  const int m = std::min<int>(options.count, static_cast<int>(plan.ranking.size()));
  RefinedPlan out;
  out.entries.reserve(static_cast<std::size_t>(m));
  for (int i = 0; i < m; ++i) {
    const planner::RankedGrasp& g = plan.ranking[static_cast<std::size_t>(i)];
    const ClosedLoopResult r = simulate_closed_loop(scene, target, g.nodes, options.loop, target_cloud);
    RefinedEntry e;
    e.grasp = g;
    e.selection_rank = i;
    e.simulated_error = r.terminal_error;
    e.simulated_mean_error = r.terminal_mean_error;
    e.steps = r.steps;
    e.stop = r.stop;
    out.entries.push_back(std::move(e));
    if (progress) progress(i + 1, m);
  }
  const auto failed = [](const RefinedEntry& e) {
    return e.stop == LoopStop::kWorldFailed || e.stop == LoopStop::kControllerFailed;
  };
  std::stable_sort(out.entries.begin(), out.entries.end(), [&](const RefinedEntry& a, const RefinedEntry& b) {
    if (failed(a) != failed(b)) return !failed(a);
    return a.simulated_error < b.simulated_error;
  });
  out.chosen = out.entries.front().grasp;
  out.elapsed_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

}  // namespace softgrasp::sim
