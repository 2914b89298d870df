// softgrasp: offline tools on the same libraries as the daemon.
// The only translation unit that includes CLI11.

#include <CLI/CLI.hpp>

#include "commands.hpp"

int main(int argc, char** argv) {
  using namespace softgrasp::cli;
  CLI::App app{"softgrasp: grasp-point selection and soft-tissue manipulation by inverse FEM (offline tools)"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "softgrasp 0.1.0");

  MeshInfoOptions mesh_info;
  auto* mesh_info_cmd = app.add_subcommand(
      "mesh-info", "Print node/tetrahedron/surface counts, volume and element quality of a mesh");
  mesh_info_cmd->add_option("MESH", mesh_info.mesh, "Mesh file: Gmsh .msh (2.2/4.1 ASCII) or TetGen .node/.ele")
      ->required();

  SolveOptions solve;
  auto* solve_cmd =
      app.add_subcommand("solve", "Static (nonlinear) forward solve of a scene under nodal forces");
  solve_cmd->add_option("--scene", solve.scene, "Scene YAML (config/scenes/*.yaml)")->required();
  solve_cmd
      ->add_option("--load", solve.loads,
                   "Nodal force TAG:FX,FY,FZ in newtons on the mesh node with that tag (repeatable)")
      ->required();
  solve_cmd
      ->add_option("--material", solve.material, "Override the scene's material model")
      ->check(CLI::IsMember({"linear", "corotational", "neohookean"}));
  solve_cmd->add_option("--out", solve.vtu_out, "Write the result as VTU (displacement, von Mises stress)");
  solve_cmd->add_option("--csv", solve.csv_out, "Write nodal displacements as CSV: tag,ux,uy,uz (m)");
  solve_cmd->add_option("--load-steps", solve.load_steps, "Load increments for the Newton solve (0: default)")
      ->check(CLI::NonNegativeNumber);

  // Closed-loop options shared by `plan --refine` and `simulate`.
  const auto add_loop_options = [](CLI::App* cmd, LoopCliOptions& loop) {
    cmd->add_option("--world-material", loop.world_material,
                    "Material law of the simulated world (the controller uses the scene's)")
        ->check(CLI::IsMember({"linear", "corotational", "neohookean"}))
        ->capture_default_str();
    cmd->add_option("--world-stiffness", loop.world_stiffness, "World Young's modulus as a multiple of the scene's")
        ->capture_default_str();
    cmd->add_option("--max-steps", loop.max_steps, "Closed-loop step limit")
        ->capture_default_str();
    cmd->add_option("--step-bound", loop.step_bound,
                    "Largest grasp motion per step and axis in m (0: a quarter of the mean edge length)")
        ->capture_default_str();
    cmd->add_option("--controller-update", loop.controller_update,
                    "How the controller's model follows the world: model (eq. 9, the paper) or world (oracle)")
        ->check(CLI::IsMember({"model", "world"}))
        ->capture_default_str();
  };

  PlanOptions plan;
  auto* plan_cmd = app.add_subcommand(
      "plan", "Choose grasp points for a target by inverse FEM (paper eqs. 10-11); rank every candidate or pair");
  plan_cmd->add_option("--scene", plan.scene, "Scene YAML (config/scenes/*.yaml)")->required();
  auto* plan_keys = plan_cmd->add_option("--target-keypoints", plan.target_keypoints,
                                         "Key-point CSV: header x,y,z,tx,ty,tz, one key point per row (m, mesh frame)");
  auto* plan_cloud = plan_cmd->add_option("--target-cloud", plan.target_cloud,
                                          "Target point cloud (.ply, .pcd, .xyz; m, mesh frame)");
  plan_keys->excludes(plan_cloud);
  plan_cmd->add_option("--arms", plan.arms, "Number of grasp points K (arms)")
      ->capture_default_str();
  plan_cmd
      ->add_option("--method", plan.method,
                   "Selection: auto (exact if C(n,K) <= 2e6, else sparse), exact (enumeration), sparse (greedy + "
                   "swaps), paper (all-candidate QP, top |dlambda|), distance (baseline)")
      ->check(CLI::IsMember({"auto", "exact", "sparse", "paper", "distance"}))
      ->capture_default_str();
  plan_cmd->add_option("--refine", plan.refine,
                       "Re-rank the best M candidates (pairs) by closed-loop simulation; the refined best becomes "
                       "grasp_nodes (0: off)")
      ->capture_default_str();
  plan_cmd->add_option("--force-bound", plan.force_bound, "Per-candidate force bound |dlambda_i| <= F in N (0: none)")
      ->capture_default_str();
  plan_cmd->add_option("--top", plan.top, "Ranking entries shown (human output; JSON lists all)")
      ->capture_default_str();
  plan_cmd->add_flag("--json", plan.json, "JSON on stdout: grasp_nodes, ranking (best first), timing_ms, ...");
  add_loop_options(plan_cmd, plan.loop);

  SimulateOptions simulate;
  auto* sim_cmd = app.add_subcommand(
      "simulate", "Closed-loop manipulation from given grasp points on a nonlinear FEM world (paper section 5.2)");
  sim_cmd->add_option("--scene", simulate.scene, "Scene YAML (config/scenes/*.yaml)")->required();
  sim_cmd->add_option("--grasp", simulate.grasp, "Grasp node tag(s): TAG or TAG,TAG")->required();
  auto* sim_keys = sim_cmd->add_option("--target-keypoints", simulate.target_keypoints,
                                       "Key-point CSV: header x,y,z,tx,ty,tz, one key point per row (m, mesh frame)");
  auto* sim_cloud = sim_cmd->add_option("--target-cloud", simulate.target_cloud,
                                        "Target point cloud (.ply, .pcd, .xyz; m, mesh frame)");
  sim_keys->excludes(sim_cloud);
  sim_cmd->add_flag("--json", simulate.json, "JSON on stdout: error_history, terminal e_f / e_s, Chamfer, ...");
  add_loop_options(sim_cmd, simulate.loop);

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
  return kExitUsage;
}
