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

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? kExitOk : kExitUsage;
  }

  if (*mesh_info_cmd) return run_mesh_info(mesh_info);
  if (*solve_cmd) return run_solve(solve);
  return kExitUsage;
}
