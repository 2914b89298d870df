// softgrasp: offline tools on the same libraries as the daemon.
// The only translation unit that includes CLI11.

#include <CLI/CLI.hpp>
#include <array>
#include <cstddef>
#include <span>
#include <string>
#include <string_view>
#include <type_traits>

#include "commands.hpp"
#include "data_dir.hpp"
#include "option_range.hpp"
#include "option_ranges.hpp"
#include "softgrasp/core/enum_names.hpp"
#include "softgrasp/core/error.hpp"
#include "softgrasp/core/spelling.hpp"

namespace {

/// An option whose value is one of `names` (in the enum's order), parsed
/// once into `out` by `parse` (std::string_view -> std::optional<E>).
/// Anything else is a usage error naming the option: "--method: expected
/// auto, exact, ... or distance, got 'x'" with a "did you mean" hint. The
/// help lists the choices and shows `out`'s default.
template <typename T, std::size_t N, typename Parse>
CLI::Option* add_choice(CLI::App* cmd, const std::string& name, T& out, const std::string& description,
                        const std::array<std::string_view, N>& names, Parse parse) {
  const std::span<const std::string_view> choices(names);
  std::string shown = "{";
  for (std::size_t i = 0; i < N; ++i) shown += std::string(i > 0 ? "," : "") + std::string(names[i]);
  shown += "}";
  CLI::Option* option = cmd->add_option_function<std::string>(
      name, [&out, parse](const std::string& s) { out = *parse(s); }, description);
  option->check(CLI::Validator(
      [choices, parse](std::string& s) {
        return parse(s) ? std::string() : softgrasp::core::not_a_choice(s, choices);
      },
      shown));
  if constexpr (std::is_enum_v<T>) option->default_str(std::string(softgrasp::core::enum_name(names, out)));
  return option;
}

/// A numeric option whose value must lie in `range` (option_ranges.hpp),
/// parsed once into `out`. Anything else (a word, NaN, infinity, a
/// negative count, a value past the bounds) is a usage error naming the
/// option: "--timeout: expected a number of seconds in (0, 3600], got nan".
/// The help shows the range and `out`'s default, which must be in it.
template <typename T>
CLI::Option* add_number(CLI::App* cmd, const std::string& name, T& out, const std::string& description,
                        const softgrasp::cli::Range<T>& range) {
  using softgrasp::cli::parse_in_range;
  SOFTGRASP_INVARIANT(softgrasp::cli::in_range(range, out));
  CLI::Option* option = cmd->add_option_function<std::string>(
      name, [&out, range](const std::string& s) { out = *parse_in_range(s, range); }, description);
  option->check(CLI::Validator(
      [range](std::string& s) {
        auto value = parse_in_range(s, range);
        return value ? std::string() : std::move(value).error();
      },
      softgrasp::cli::range_text(range)));
  option->type_name(std::is_floating_point_v<T> ? "FLOAT" : "INT");
  option->default_str(softgrasp::cli::number_text(out));
  return option;
}

// The command line, then the chosen command. Everything here may throw
// (an allocation, a CLI11 callback); main() turns it into an exit code.
int run(int argc, char** argv) {
  using namespace softgrasp::cli;
  namespace ranges = softgrasp::cli::ranges;
  CLI::App app{
      "softgrasp: grasp-point selection and soft-tissue manipulation by inverse FEM (offline tools)"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "softgrasp 0.1.0");

  MeshInfoOptions mesh_info;
  auto* mesh_info_cmd = app.add_subcommand(
      "mesh-info", "Print node/tetrahedron/surface counts, volume and element quality of a mesh");
  mesh_info_cmd
      ->add_option("MESH", mesh_info.mesh, "Mesh file: Gmsh .msh (2.2/4.1 ASCII) or TetGen .node/.ele")
      ->required();

  SolveOptions solve;
  auto* solve_cmd =
      app.add_subcommand("solve", "Static (nonlinear) forward solve of a scene under nodal forces");
  solve_cmd->add_option("--scene", solve.scene, "Scene YAML (config/scenes/*.yaml)")->required();
  solve_cmd
      ->add_option("--load", solve.loads,
                   "Nodal force TAG:FX,FY,FZ in newtons on the mesh node with that tag (repeatable)")
      ->required();
  add_choice(solve_cmd, "--material", solve.material, "Override the scene's material model",
             softgrasp::fem::kMaterialModelNames, softgrasp::fem::parse_material_model);
  solve_cmd->add_option("--out", solve.vtu_out, "Write the result as VTU (displacement, von Mises stress)");
  solve_cmd->add_option("--csv", solve.csv_out, "Write nodal displacements as CSV: tag,ux,uy,uz (m)");
  add_number(solve_cmd, "--load-steps", solve.load_steps,
             "Initial load increments of the Newton solve (0: the solver's default; it halves an increment "
             "that fails by itself)",
             ranges::kLoadSteps);

  // Closed-loop options shared by `plan --refine` and `simulate`.
  const auto add_loop_options = [](CLI::App* cmd, LoopCliOptions& loop) {
    add_choice(cmd, "--world-material", loop.world_material,
               "Material law of the simulated world (the controller uses the scene's)",
               softgrasp::fem::kMaterialModelNames, softgrasp::fem::parse_material_model);
    add_number(cmd, "--world-stiffness", loop.world_stiffness,
               "World Young's modulus as a multiple of the scene's", ranges::kWorldStiffness);
    add_number(cmd, "--max-steps", loop.max_steps, "Closed-loop step limit", ranges::kMaxSteps);
    add_number(cmd, "--step-bound", loop.step_bound,
               "Largest grasp motion per step and axis in m (0: a quarter of the mean edge length)",
               ranges::kStepBound);
    add_choice(cmd, "--controller-update", loop.controller_update,
               "How the controller's model follows the world: model (eq. 9, the paper) or world (oracle)",
               softgrasp::sim::kControllerUpdateNames, softgrasp::sim::parse_controller_update);
    cmd->add_flag("--adaptive-step", loop.adaptive_step,
                  "Halve the per-step bound each time the feature error rises (not the paper's control)");
  };

  PlanOptions plan;
  auto* plan_cmd = app.add_subcommand(
      "plan",
      "Choose grasp points for a target by inverse FEM (paper eqs. 10-11); rank every candidate or pair");
  plan_cmd->add_option("--scene", plan.scene, "Scene YAML (config/scenes/*.yaml)")->required();
  auto* plan_keys =
      plan_cmd->add_option("--target-keypoints", plan.target_keypoints,
                           "Key-point CSV: header x,y,z,tx,ty,tz, one key point per row (m, mesh frame)");
  auto* plan_cloud = plan_cmd->add_option("--target-cloud", plan.target_cloud,
                                          "Target point cloud (.ply, .pcd, .xyz; m, mesh frame)");
  plan_keys->excludes(plan_cloud);
  add_number(plan_cmd, "--arms", plan.arms, "Number of grasp points K (arms; a cell has at most 2)",
             ranges::kArms);
  add_choice(plan_cmd, "--method", plan.method,
             "Selection: auto (exact if C(n,K) <= 2e6, else sparse), exact (enumeration), sparse (greedy + "
             "swaps), paper (all-candidate QP, top |dlambda|), distance (baseline)",
             softgrasp::planner::kGraspMethodNames, softgrasp::planner::parse_grasp_method);
  add_choice(plan_cmd, "--linearisation", plan.linearisation,
             "Where W is linearised: rest (the paper's; one factorisation) or secant (1/2 (W(rest) + "
             "W(x*)), x* estimated from the target by a nonlinear solve; for large deformations)",
             softgrasp::planner::kLinearisationNames, softgrasp::planner::parse_linearisation);
  add_number(plan_cmd, "--refine", plan.refine,
             "Re-rank the best M candidates (pairs) by closed-loop simulation; the refined best becomes "
             "grasp_nodes (0: off)",
             ranges::kRefine);
  add_number(plan_cmd, "--force-bound", plan.force_bound,
             "Per-candidate force bound |dlambda_i| <= F in N (0: none)", ranges::kForceBound);
  add_number(plan_cmd, "--top", plan.top, "Ranking entries shown (human output; JSON lists all)",
             ranges::kTop);
  plan_cmd->add_flag("--json", plan.json,
                     "JSON on stdout: grasp_nodes, ranking (best first), timing_ms, ...");
  add_loop_options(plan_cmd, plan.loop);

  SimulateOptions simulate;
  auto* sim_cmd = app.add_subcommand(
      "simulate",
      "Closed-loop manipulation from given grasp points on a nonlinear FEM world (paper section 5.2)");
  sim_cmd->add_option("--scene", simulate.scene, "Scene YAML (config/scenes/*.yaml)")->required();
  sim_cmd->add_option("--grasp", simulate.grasp, "Grasp node tag(s): TAG or TAG,TAG")->required();
  auto* sim_keys =
      sim_cmd->add_option("--target-keypoints", simulate.target_keypoints,
                          "Key-point CSV: header x,y,z,tx,ty,tz, one key point per row (m, mesh frame)");
  auto* sim_cloud = sim_cmd->add_option("--target-cloud", simulate.target_cloud,
                                        "Target point cloud (.ply, .pcd, .xyz; m, mesh frame)");
  sim_keys->excludes(sim_cloud);
  sim_cmd->add_flag("--json", simulate.json,
                    "JSON on stdout: error_history, terminal e_f / e_s, Chamfer, ...");
  add_loop_options(sim_cmd, simulate.loop);

  BenchPlannerOptions bench;
  auto* bench_cmd = app.add_subcommand("bench", "Benchmarks (docs/bench/)");
  bench_cmd->require_subcommand(1);
  auto* bench_planner_cmd = bench_cmd->add_subcommand(
      "planner",
      "The paper's section 5.2 protocol: random forced targets (libfem or CalculiX, Neo-Hookean), planner vs "
      "distance baseline vs exhaustive closed-loop oracle; CSV, summary and PNG plots in --out");
  bench_planner_cmd->add_option("--scene", bench.scenes,
                                "Scene YAML (repeatable; default config/scenes/liver.yaml and tissue.yaml)");
  add_number(bench_planner_cmd, "--trials", bench.trials, "Random targets per scene, arms and source",
             ranges::kTrials);
  add_number(bench_planner_cmd, "--dual-trials", bench.dual_trials,
             "Random targets for the dual-arm runs (190 closed loops each; 0: as --trials)",
             ranges::kDualTrials);
  add_number(bench_planner_cmd, "--first-trial", bench.first_trial,
             "Index of the first target (target i draws from seed and i; splits a run)", ranges::kFirstTrial);
  add_number(bench_planner_cmd, "--seed", bench.seed, "Seed of the std::mt19937_64 force draws",
             ranges::kSeed);
  add_choice(
      bench_planner_cmd, "--arms", bench.arms, "1 (single-arm), 2 (dual-arm) or both", kBenchArmsNames,
      [](std::string_view s) { return softgrasp::core::enum_from_name<BenchArms>(kBenchArmsNames, s); });
  auto* bench_source = add_choice(
      bench_planner_cmd, "--source", bench.source,
      "Who makes the targets: libfem, calculix (ccx NLGEOM, NEO HOOKE) or both", kBenchSourceNames,
      [](std::string_view s) { return softgrasp::core::enum_from_name<BenchSource>(kBenchSourceNames, s); });
  bench_planner_cmd
      ->add_option("--target-keypoints", bench.target_keypoints,
                   "Evaluate this key-point CSV target instead of random ones (planner, distance, oracle)")
      ->excludes(bench_source);
  bench_planner_cmd->add_option("--out", bench.out, "Output directory")->capture_default_str();
  add_number(bench_planner_cmd, "--time-budget", bench.time_budget,
             "Per-run wall-time budget in s: no new target after it (the summary says how many ran; 0: none)",
             ranges::kLongRun);
  add_number(bench_planner_cmd, "--max-feature-motion", bench.max_feature_motion,
             "Bound on a target's largest feature motion, as a fraction of the mesh's bounding-box "
             "diagonal: past it the forces are halved and the target made again (0: no bound)",
             ranges::kFeatureMotion);
  add_number(bench_planner_cmd, "--refine-count", bench.refine_count,
             "Also judge the refined planner: the best of the planner's first M entries by the "
             "oracle's closed loop, as plan --refine M (0: not reported)",
             ranges::kRefine);
  bench_planner_cmd
      ->add_option("--oracle-from", bench.oracle_from,
                   "Read the oracle back from an earlier run's CSVs in this directory (same scene, arms, "
                   "source, seed and loop options) instead of running it")
      ->check(CLI::ExistingDirectory);
  bench_planner_cmd->add_flag("--no-plots", bench.no_plots, "Do not call the plot script");
  // The default as this executable resolves it (data_dir.hpp), so --help
  // shows where an installed or a built tree looks.
  std::string default_plot_script_text;
  try {
    default_plot_script_text = default_plot_script().string();
  } catch (const softgrasp::core::Error& e) {
    default_plot_script_text = e.what();
  }
  bench_planner_cmd->add_option("--plot-script", bench.plot_script,
                                "Plot script (default " + default_plot_script_text + ")");
  add_loop_options(bench_planner_cmd, bench.loop);

  // DDS tools (docs/topics.md): --dds-config / --domain / --prefix on each.
  const auto add_dds_options = [](CLI::App* cmd, DdsCliOptions& dds) {
    cmd->add_option("--dds-config", dds.config,
                    "Cyclone DDS XML (default: $CYCLONEDDS_URI; config/dds/loopback.xml for a local cell)");
    add_number(cmd, "--domain", dds.domain, "DDS domain id (softgraspd's dds.domain_id)", ranges::kDomain);
    cmd->add_option("--prefix", dds.prefix, "Topic prefix (the daemon's dds.topic_prefix)")
        ->capture_default_str();
  };

  MonitorOptions monitor;
  auto* monitor_cmd = app.add_subcommand("monitor",
                                         "Live view of the daemon over DDS: mode, errors, loop statistics, "
                                         "health, plan, replies to commands and goals");
  add_dds_options(monitor_cmd, monitor.dds);
  monitor_cmd->add_flag("--once", monitor.once, "Print one view and exit");
  add_number(monitor_cmd, "--count", monitor.count, "Print N views and exit (0: until Ctrl-C)",
             ranges::kViews);
  add_number(monitor_cmd, "--timeout", monitor.timeout_s,
             "Exit after S seconds (0: none; exit 5 if nothing arrived)", ranges::kLongRun);

  CmdOptions cmd;
  auto* cmd_cmd = app.add_subcommand(
      "cmd",
      "Send a command to the daemon over DDS and print its reply (exit 0 accepted, 4 rejected, 5 none)");
  add_dds_options(cmd_cmd, cmd.dds);
  add_choice(cmd_cmd, "COMMAND", cmd.command, "plan | start | pause | resume | stop | abort | reset",
             softgrasp::messages::kCommandKindNames, softgrasp::messages::parse_command_kind)
      ->required();
  add_number(cmd_cmd, "--timeout", cmd.timeout_s, "Seconds to wait for the daemon's reply (exit 5 without)",
             ranges::kReplyTimeout);

  GoalOptions goal;
  auto* goal_cmd =
      app.add_subcommand("goal",
                         "Send a manipulation goal (target key points or cloud) over DDS and wait for the "
                         "daemon's answer (exit 0 accepted, 4 rejected, 5 none)");
  add_dds_options(goal_cmd, goal.dds);
  auto* goal_keys = goal_cmd->add_option("--target-keypoints", goal.target_keypoints,
                                         "Key-point CSV: header x,y,z,tx,ty,tz, one key point per row (m)");
  auto* goal_cloud =
      goal_cmd->add_option("--target-cloud", goal.target_cloud, "Target point cloud (.ply, .pcd, .xyz; m)");
  goal_keys->excludes(goal_cloud);
  add_number(goal_cmd, "--arms", goal.arms, "Number of grasp points K (arms)", ranges::kArms);
  add_choice(goal_cmd, "--method", goal.method,
             "Selection method for the daemon's planner (default: the cell's control.default_method)",
             softgrasp::planner::kGraspMethodNames, softgrasp::planner::parse_grasp_method);
  add_number(goal_cmd, "--timeout", goal.timeout_s,
             "Seconds to wait for the daemon's reply, accepted or rejected (exit 5 without)",
             ranges::kReplyTimeout);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? kExitOk : kExitUsage;
  }

  if (*mesh_info_cmd) return run_mesh_info(mesh_info);
  if (*solve_cmd) return run_solve(solve);
  if (*plan_cmd) return run_plan(plan);
  if (*sim_cmd) return run_simulate(simulate);
  if (*bench_planner_cmd) return run_bench_planner(bench);
  if (*monitor_cmd) return run_monitor(monitor);
  if (*cmd_cmd) return run_cmd(cmd);
  if (*goal_cmd) return run_goal(goal);
  return kExitUsage;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (...) {  // each command reports its own; this is what escapes the parsing
    return softgrasp::cli::report_exception({});
  }
}
