// `softgrasp plan`: grasp-point selection for a scene and a target (key
// points or a point cloud), with the full ranking, timing and an optional
// refinement by closed-loop simulation. Human output by default, JSON with
// --json (docs/planner.md, "CLI").

#include <fmt/core.h>

#include <algorithm>
#include <cstdio>
#include <string>
#include <vector>

#include "commands.hpp"
#include "json_writer.hpp"
#include "loop_options.hpp"
#include "softgrasp/core/error.hpp"
#include "softgrasp/fem/scene.hpp"
#include "softgrasp/planner/grasp_selection.hpp"
#include "softgrasp/sim/refinement.hpp"
#include "target_input.hpp"

namespace softgrasp::cli {
namespace {

std::string tags_text(const std::vector<fem::Tag>& tags) {
  std::string s;
  for (std::size_t i = 0; i < tags.size(); ++i) s += fmt::format("{}{}", i ? "," : "", tags[i]);
  return s;
}

std::vector<std::int64_t> as_ints(const std::vector<fem::Tag>& tags) { return {tags.begin(), tags.end()}; }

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
  JsonWriter j;
  j.begin_object();
  j.key("scene").value(scene.path.string());
  j.key("target").begin_object();
  j.key("source").value(input.target.source);
  j.key("kind").value(input.target.kind == planner::TargetKind::kKeyPoints ? "keypoints" : "cloud");
  j.key("features").value(input.target.size());
  j.key("max_displacement_m").value(input.target.max_displacement());
  j.end_object();
  j.key("method").value(planner::to_string(plan.method));
  j.key("linearisation").value(planner::to_string(plan.linearisation));
  j.key("arms").value(plan.arms);
  j.key("candidates").value(plan.num_candidates);
  const std::vector<fem::Tag>& chosen = refined != nullptr ? refined->chosen.tags : plan.chosen.tags;
  j.key("grasp_nodes").integers(as_ints(chosen));
  j.key("selection_grasp_nodes").integers(as_ints(plan.chosen.tags));
  j.key("predicted_error").value(plan.chosen.predicted_error);
  j.key("predicted_mean_error").value(plan.predicted_mean_error);
  j.key("initial_error").value(plan.initial_error);
  j.key("delta_lambda_N")
      .numbers({plan.delta_lambda.data(), static_cast<std::size_t>(plan.delta_lambda.size())});
  j.key("ranking").begin_array();
  for (const planner::RankedGrasp& r : plan.ranking) {
    j.begin_object();
    j.key("nodes").integers(as_ints(r.tags));
    j.key("predicted_error").value(r.predicted_error);
    j.key("score").value(r.score);
    j.end_object();
  }
  j.end_array();
  if (refined != nullptr) {
    j.key("refined_ranking").begin_array();
    for (const sim::RefinedEntry& e : refined->entries) {
      j.begin_object();
      j.key("nodes").integers(as_ints(e.grasp.tags));
      j.key("predicted_error").value(e.grasp.predicted_error);
      j.key("simulated_error").value(e.simulated_error);
      j.key("simulated_mean_error").value(e.simulated_mean_error);
      j.key("selection_rank").value(e.selection_rank + 1);
      j.key("steps").value(e.steps);
      j.key("stop").value(sim::to_string(e.stop));
      j.end_object();
    }
    j.end_array();
  }
  j.key("notes").begin_array();
  for (const std::string& n : plan.notes) j.value(n);
  j.end_array();
  j.key("timing_ms").begin_object();
  j.key("setup").value(plan.timing.setup_ms);
  j.key("target_configuration").value(plan.timing.target_configuration_ms);
  j.key("compliance").value(plan.timing.compliance_ms);
  j.key("selection").value(plan.timing.selection_ms);
  j.key("ranking").value(plan.timing.ranking_ms);
  j.key("planning").value(plan.timing.planning_ms);
  j.key("target").value(input.target.diagnostics.elapsed_ms);
  if (refined != nullptr) j.key("refinement").value(refined->elapsed_ms);
  j.end_object();
  j.end_object();
  fmt::print("{}", j.str());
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
  const std::size_t shown =
      std::min<std::size_t>(plan.ranking.size(), static_cast<std::size_t>(std::max(top, 1)));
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
    so.method = planner::grasp_method_from_string(options.method, "--method");
    so.force_bound = options.force_bound;
    const auto linearisation = planner::parse_linearisation(options.linearisation);
    if (!linearisation) {
      throw core::InputError(
          fmt::format("--linearisation {}: expected rest or secant", options.linearisation));
    }
    so.linearisation = *linearisation;
    if (options.refine < 0)
      throw core::InputError(fmt::format("--refine {}: expected M >= 0 (0: off)", options.refine));
    if (options.top < 1) throw core::InputError(fmt::format("--top {}: expected N >= 1", options.top));
    if (!(options.force_bound >= 0.0)) {
      throw core::InputError(
          fmt::format("--force-bound {}: expected a force >= 0 N (0: none)", options.force_bound));
    }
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
