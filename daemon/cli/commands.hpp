#pragma once
// The `softgrasp` subcommands as plain functions on plain option structs, so
// that only main.cpp sees CLI11 and each command stays testable on its own.
// Each returns the process exit code (see ExitCode).

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace softgrasp::cli {

enum ExitCode : int {
  kExitOk = 0,
  /// Command line not understood (CLI11 uses 105-ish codes; we map to 2).
  kExitUsage = 2,
  /// A user input (mesh, scene, argument value) is wrong; message on stderr.
  kExitInput = 3,
  /// The computation did not succeed (e.g. the nonlinear solve diverged).
  kExitFailed = 4,
};

struct MeshInfoOptions {
  std::filesystem::path mesh;
};
int run_mesh_info(const MeshInfoOptions& options);

struct SolveOptions {
  std::filesystem::path scene;
  /// "TAG:FX,FY,FZ" (N), one per loaded node.
  std::vector<std::string> loads;
  /// Overrides the scene's material model when set.
  std::optional<std::string> material;
  std::optional<std::filesystem::path> vtu_out;
  std::optional<std::filesystem::path> csv_out;
  int load_steps = 0;  // 0: the solver's default
};
int run_solve(const SolveOptions& options);

/// Options of the closed loop shared by `plan --refine` and `simulate`.
struct LoopCliOptions {
  /// World material law: linear | corotational | neohookean.
  std::string world_material = "neohookean";
  /// World E = this × the scene's E.
  double world_stiffness = 1.0;
  int max_steps = 100;
  /// Per-step grasp motion bound (m); 0: a quarter of the mean edge length.
  double step_bound = 0.0;
  /// "model" (eq. 9, the paper) or "world" (oracle positions).
  std::string controller_update = "model";
};

struct PlanOptions {
  std::filesystem::path scene;
  std::optional<std::filesystem::path> target_keypoints;
  std::optional<std::filesystem::path> target_cloud;
  int arms = 1;
  /// auto | exact | sparse | paper | distance.
  std::string method = "auto";
  /// Re-rank the best M entries by closed-loop simulation (0: off).
  int refine = 0;
  /// Per-candidate force bound (N), 0: none.
  double force_bound = 0.0;
  /// Ranking entries shown in the human output (JSON has all).
  int top = 10;
  bool json = false;
  LoopCliOptions loop;
};
int run_plan(const PlanOptions& options);

struct SimulateOptions {
  std::filesystem::path scene;
  std::optional<std::filesystem::path> target_keypoints;
  std::optional<std::filesystem::path> target_cloud;
  /// TAG or TAG,TAG: mesh node tags of the grasp points.
  std::string grasp;
  bool json = false;
  LoopCliOptions loop;
};
int run_simulate(const SimulateOptions& options);

}  // namespace softgrasp::cli
