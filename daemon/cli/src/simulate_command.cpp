// `softgrasp simulate`: the closed-loop manipulation from given grasp
// points towards a target, on a forward nonlinear FEM world (the paper's
// §5.2 validation): prints the feature-error history and the terminal
// figures (e_f, e_s = e_f / n_f, Chamfer). JSON with --json.

#include <fmt/core.h>

#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "commands.hpp"
#include "loop_options.hpp"
#include "softgrasp/core/error.hpp"
#include "softgrasp/fem/scene.hpp"
#include "softgrasp/sim/closed_loop.hpp"
#include "target_input.hpp"

namespace softgrasp::cli {
namespace {

nlohmann::ordered_json chamfer_json(const cloud::ChamferResult& c) {
  return {{"distance", c.distance}, {"a_to_b", c.a_to_b}, {"b_to_a", c.b_to_a}};
}

}  // namespace

int run_simulate(const SimulateOptions& options) {
  try {
    const fem::Scene scene = fem::load_scene(options.scene);
    const std::vector<fem::Index> grasp = sim::parse_grasp_tags(scene, options.grasp, "--grasp");
    const sim::ClosedLoopOptions loop = closed_loop_options(options.loop);
    const TargetInput input = load_target_input(scene, options.target_keypoints, options.target_cloud);
    fmt::print(stderr, "softgrasp simulate: closed loop from node(s) {} ({} world, at most {} steps) ...\n",
               options.grasp, fem::to_string(loop.world_material), loop.max_steps);
    std::fflush(stderr);
    const sim::ClosedLoopResult r =
        sim::simulate_closed_loop(scene, input.target, grasp, loop, input.cloud_or_null());
    const bool ok = r.stop != sim::LoopStop::kWorldFailed && r.stop != sim::LoopStop::kControllerFailed;
    if (!ok) fmt::print(stderr, "softgrasp simulate: {}: {}\n", sim::to_string(r.stop), r.message);

    const double nf = static_cast<double>(r.num_features);
    if (options.json) {
      using Json = nlohmann::ordered_json;
      Json j;
      j["scene"] = scene.path.string();
      j["target"] = input.target.source;
      j["grasp_nodes"] = r.grasp_tags;
      j["world_material"] = fem::to_string(loop.world_material);
      j["world_stiffness_scale"] = loop.world_stiffness_scale;
      j["features"] = r.num_features;
      j["error_history"] = r.error_history;
      j["initial_error"] = r.initial_error;
      j["terminal_error"] = r.terminal_error;
      j["terminal_mean_error"] = r.terminal_mean_error;
      j["best_error"] = r.best_error;
      j["best_step"] = r.best_step;
      j["chamfer_against"] = r.chamfer_against_cloud ? "cloud" : "features";
      j["chamfer_initial"] = chamfer_json(r.chamfer_initial);
      j["chamfer_terminal"] = chamfer_json(r.chamfer_terminal);
      j["steps"] = r.steps;
      j["stop"] = sim::to_string(r.stop);
      j["step_bound_cuts"] = r.step_bound_cuts;
      j["message"] = r.message;
      j["grasp_travel_m"] = std::vector<double>(r.grasp_travel.begin(), r.grasp_travel.end());
      j["timing_ms"] = {{"total", r.elapsed_ms},
                        {"controller", r.controller_ms},
                        {"world", r.world_ms},
                        {"target", input.target.diagnostics.elapsed_ms}};
      j["world_newton_iterations"] = r.world_newton_iterations;
      // Non-finite numbers are written as null; bytes that are not UTF-8 (a path) as U+FFFD.
      fmt::print("{}\n", j.dump(2, ' ', false, Json::error_handler_t::replace));
    } else {
      fmt::print("scene       {} ({})\n", scene.name, scene.path.string());
      fmt::print("target      {}\n", describe_target(input));
      fmt::print("grasp       node{} {}\n", grasp.size() > 1 ? "s" : "", tags_text(r.grasp_tags));
      fmt::print("world       {} (E = {:.4g} x scene), controller {} with the {} update\n",
                 fem::to_string(loop.world_material), loop.world_stiffness_scale,
                 fem::to_string(scene.material.model),
                 loop.update == sim::ControllerUpdate::kModelPropagation ? "eq. 9" : "world-position");
      fmt::print("history     {:>5} {:>14} {:>14}\n", "step", "e_f (m^2)", "e_s (m^2)");
      for (std::size_t k = 0; k < r.error_history.size(); ++k) {
        fmt::print("            {:>5} {:>14.4e} {:>14.4e}\n", k, r.error_history[k], r.error_history[k] / nf);
      }
      fmt::print("stop        {} after {} steps: {}\n", sim::to_string(r.stop), r.steps, r.message);
      fmt::print(
          "terminal    e_f = {:.4e} m^2, e_s = {:.4e} m^2 (initial e_f = {:.4e} m^2, best {:.4e} at step "
          "{})\n",
          r.terminal_error, r.terminal_mean_error, r.initial_error, r.best_error, r.best_step);
      fmt::print(
          "chamfer     {:.4g} -> {:.4g} m ({})\n", r.chamfer_initial.distance, r.chamfer_terminal.distance,
          r.chamfer_against_cloud ? "world surface vs target cloud" : "feature points vs their targets");
      std::string travel;
      for (Eigen::Index i = 0; i < r.grasp_travel.size(); ++i)
        travel += fmt::format("{}{:+.4g}", i ? ", " : "", r.grasp_travel[i]);
      fmt::print("travel      ({}) m\n", travel);
      fmt::print("timing      {:.0f} ms (controller {:.1f} ms, world {:.0f} ms, {} Newton iterations)\n",
                 r.elapsed_ms, r.controller_ms, r.world_ms, r.world_newton_iterations);
    }
    return ok ? kExitOk : kExitFailed;
  } catch (...) {
    return report_exception("simulate");
  }
}

}  // namespace softgrasp::cli
