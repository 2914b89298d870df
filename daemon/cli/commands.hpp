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

}  // namespace softgrasp::cli
