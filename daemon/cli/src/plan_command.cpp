// `softgrasp plan`: grasp-point selection for a scene and a target (key
// points or a point cloud), with the full ranking, timing and an optional
// refinement by closed-loop simulation. Human output by default, JSON with
// --json (docs/planner.md, "CLI").

#include <fmt/core.h>

#include <algorithm>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "commands.hpp"
#include "loop_options.hpp"
#include "softgrasp/core/error.hpp"
#include "softgrasp/fem/scene.hpp"
#include "softgrasp/planner/grasp_selection.hpp"
#include "softgrasp/sim/refinement.hpp"
#include "target_input.hpp"

namespace softgrasp::cli {
namespace {

std::string_view score_unit(planner::GraspMethod m) {
  switch (m) {
    case planner::GraspMethod::kPaper:
      return "N (sum of |dlambda|)";
    case planner::GraspMethod::kDistance:
      return "m (displacement)";
    default:
      return "m^2 (predicted e_f)";
  }
}

void write_json(const fem::Scene& scene, const TargetInput& input, const planner::GraspPlan& plan,
                const sim::RefinedPlan* refined) {
  using Json = nlohmann::ordered_json;
  Json j;
  j["scene"] = scene.path.string();
  j["target"] = {{"source", input.target.source},
                 {"kind", input.target.kind == planner::TargetKind::kKeyPoints ? "keypoints" : "cloud"},
                 {"features", input.target.size()},
                 {"max_displacement_m", input.target.max_displacement()}};
  j["method"] = planner::to_string(plan.method);
  j["linearisation"] = planner::to_string(plan.linearisation);
  j["arms"] = plan.arms;
  j["candidates"] = plan.num_candidates;
  j["grasp_nodes"] = refined != nullptr ? refined->chosen.tags : plan.chosen.tags;
  j["selection_grasp_nodes"] = plan.chosen.tags;
  j["predicted_error"] = plan.chosen.predicted_error;
  j["predicted_mean_error"] = plan.predicted_mean_error;
  j["initial_error"] = plan.initial_error;
  j["delta_lambda_N"] = std::vector<double>(plan.delta_lambda.begin(), plan.delta_lambda.end());
  Json& ranking = j["ranking"] = Json::array();
  for (const planner::RankedGrasp& r : plan.ranking) {
    ranking.push_back({{"nodes", r.tags}, {"predicted_error", r.predicted_error}, {"score", r.score}});
  }
  if (refined != nullptr) {
    Json& entries = j["refined_ranking"] = Json::array();
    for (const sim::RefinedEntry& e : refined->entries) {
      entries.push_back({{"nodes", e.grasp.tags},
                         {"predicted_error", e.grasp.predicted_error},
                         {"simulated_error", e.simulated_error},
                         {"simulated_mean_error", e.simulated_mean_error},
                         {"selection_rank", e.selection_rank + 1},
                         {"steps", e.steps},
                         {"stop", sim::to_string(e.stop)}});
    }
  }
  j["notes"] = plan.notes;
  Json& timing = j["timing_ms"];
  timing["setup"] = plan.timing.setup_ms;
  timing["target_configuration"] = plan.timing.target_configuration_ms;
  timing["compliance"] = plan.timing.compliance_ms;
  timing["selection"] = plan.timing.selection_ms;
  timing["ranking"] = plan.timing.ranking_ms;
  timing["planning"] = plan.timing.planning_ms;
  timing["target"] = input.target.diagnostics.elapsed_ms;
  if (refined != nullptr) timing["refinement"] = refined->elapsed_ms;
  // Non-finite numbers are written as null; bytes that are not UTF-8 (a path) as U+FFFD.
  fmt::print("{}\n", j.dump(2, ' ', false, Json::error_handler_t::replace));
}

void write_human(const fem::Scene& scene, const TargetInput& input, const planner::GraspPlan& plan,
                 const sim::RefinedPlan* refined, int top) {
  fmt::print("scene       {} ({}): {} candidates, {} tetrahedra\n", scene.name, scene.path.string(),
             plan.num_candidates, scene.mesh.num_tets());
  fmt::print("target      {}\n", describe_target(input));
  fmt::print("method      {} (k = {}), {} subsets evaluated, W {}\n", planner::to_string(plan.method),
             plan.arms, plan.subsets_evaluated,
             plan.linearisation == planner::Linearisation::kSecant ? "secant between rest and the target"
                                                                   : "linearised at rest");
  fmt::print(
      "grasp       node{} {}: predicted e_f = {:.4g} m^2 (e_s = {:.4g} m^2; no grasp: e_f = {:.4g} m^2)\n",
      plan.arms > 1 ? "s" : "", tags_text(plan.chosen.tags), plan.chosen.predicted_error,
      plan.predicted_mean_error, plan.initial_error);
  for (int g = 0; g < plan.arms; ++g) {
    fmt::print("            force at {}: ({:+.4g}, {:+.4g}, {:+.4g}) N\n",
               plan.chosen.tags[static_cast<std::size_t>(g)], plan.delta_lambda[3 * g],
               plan.delta_lambda[3 * g + 1], plan.delta_lambda[3 * g + 2]);
  }
  for (const std::string& n : plan.notes) fmt::print("note        {}\n", n);
  const std::size_t shown = std::min<std::size_t>(plan.ranking.size(), static_cast<std::size_t>(top));
  fmt::print("ranking     top {} of {} (score: {})\n", shown, plan.ranking.size(), score_unit(plan.method));
  fmt::print("            {:>4}  {:<12} {:>16} {:>14}\n", "#", "nodes", "predicted e_f", "score");
  for (std::size_t i = 0; i < shown; ++i) {
    const planner::RankedGrasp& r = plan.ranking[i];
    fmt::print("            {:>4}  {:<12} {:>16.4e} {:>14.4e}\n", i + 1, tags_text(r.tags), r.predicted_error,
               r.score);
  }
  if (refined != nullptr) {
    fmt::print("refined     best {} re-ranked by closed-loop simulation (terminal e_f):\n",
               refined->entries.size());
    fmt::print("            {:>4}  {:<12} {:>16} {:>16} {:>6} {:>6}  {}\n", "#", "nodes", "simulated e_f",
               "predicted e_f", "linear", "steps", "stop");
    for (std::size_t i = 0; i < refined->entries.size(); ++i) {
      const sim::RefinedEntry& e = refined->entries[i];
      fmt::print("            {:>4}  {:<12} {:>16.4e} {:>16.4e} {:>6} {:>6}  {}\n", i + 1,
                 tags_text(e.grasp.tags), e.simulated_error, e.grasp.predicted_error, e.selection_rank + 1,
                 e.steps, sim::to_string(e.stop));
    }
    fmt::print("chosen      node{} {} (after refinement)\n", plan.arms > 1 ? "s" : "",
               tags_text(refined->chosen.tags));
  }
  fmt::print(
      "timing      planning {:.3f} ms ({}compliance {:.3f}, selection {:.3f}, ranking {:.3f}); setup {:.1f} "
      "ms; "
      "target {:.1f} ms{}\n",
      plan.timing.planning_ms,
      plan.timing.target_configuration_ms > 0.0
          ? fmt::format("target configuration {:.1f}, ", plan.timing.target_configuration_ms)
          : std::string(),
      plan.timing.compliance_ms, plan.timing.selection_ms, plan.timing.ranking_ms, plan.timing.setup_ms,
      input.target.diagnostics.elapsed_ms,
      refined != nullptr ? fmt::format("; refinement {:.0f} ms", refined->elapsed_ms) : std::string());
}

}  // namespace

int run_plan(const PlanOptions& options) {
  try {
    const fem::Scene scene = fem::load_scene(options.scene);
    planner::SelectionOptions so;
    so.arms = options.arms;
    so.method = options.method;
    so.force_bound = options.force_bound;
    so.linearisation = options.linearisation;
    const sim::ClosedLoopOptions loop = closed_loop_options(options.loop);

    const TargetInput input = load_target_input(scene, options.target_keypoints, options.target_cloud);
    const planner::GraspPlan plan = planner::plan_grasps(scene, input.target, so);

    sim::RefinedPlan refined;
    if (options.refine > 0) {
      sim::RefinementOptions ro;
      ro.count = options.refine;
      ro.loop = loop;
      refined =
          sim::refine_plan(scene, input.target, plan, ro, input.cloud_or_null(), [](int done, int total) {
            fmt::print(stderr, "softgrasp plan: refinement: simulated {}/{}\n", done, total);
            std::fflush(stderr);
          });
    }
    const sim::RefinedPlan* r = options.refine > 0 ? &refined : nullptr;
    if (options.json) {
      write_json(scene, input, plan, r);
    } else {
      write_human(scene, input, plan, r, options.top);
    }
    return kExitOk;
  } catch (...) {
    return report_exception("plan");
  }
}

}  // namespace softgrasp::cli
