#pragma once
// CalculiX (ccx 2.20) as an independent reference solver for tests: write a
// deck for a TetMesh (C3D4), run `ccx -i JOB`, read the nodal results back.
// Test and validation code only; nothing on the control path uses it.
//
// A comparison of softgrasp against CalculiX is a few lines:
//
//   CalculixCase c;
//   c.material = scene.material;                  // model, E, ν (density unused)
//   c.fixed_nodes = scene.fixed_nodes;            // internal indices, like Scene
//   c.nodal_forces[tag] = Eigen::Vector3d(0, 0, -100);  // N, keyed by node TAG
//   c.step.nonlinear = true;                      // NLGEOM (always for Neo-Hookean)
//   CalculixSolution ref = solve_with_calculix(dir, "job", scene.mesh, c);
//   Eigen::Matrix3Xd u = ...softgrasp's solve of the same case...;   // 3 × n
//   EXPECT_LT(relative_max_difference(u, ref.displacement), 1e-4);
//
// What the deck contains (one step, SI units):
//   *NODE (ccx node number = the mesh's node tag), *ELEMENT TYPE=C3D4
//   (element k = internal tet k-1, node order as TetMesh: positive volume,
//   which is ccx's C3D4 convention), *NSET NFIXED + *BOUNDARY NFIXED,1,3,
//   *MATERIAL with *ELASTIC (E, ν) for kLinear / kCorotational or
//   *HYPERELASTIC, NEO HOOKE (C10 = μ/2, D1 = 2/κ) for kNeoHookean, *DENSITY,
//   *STEP[, NLGEOM, INC=n], *STATIC (increments), *BOUNDARY for prescribed
//   displacements (ramped over the step), *CLOAD, *NODE FILE U, RF.
//   Every number is written with %.10e (ccx reads at most 20 characters per
//   field).
//
// Material correspondence (what the comparison may expect):
//   kLinear,       nonlinear=false  -> ccx linear elastic, small strain. Same
//                                      problem as softgrasp's linear solve.
//   kNeoHookean                     -> ccx NEO HOOKE with NLGEOM (ccx switches
//                                      NLGEOM on for hyperelastic materials
//                                      anyway). W = C10 (Ī1 − 3) + (J − 1)²/D1,
//                                      the same law as MaterialModel::kNeoHookean.
//   kLinear/kCorotational, nonlinear=true -> ccx *ELASTIC + NLGEOM is
//                                      St Venant–Kirchhoff (linear in Green
//                                      strain): NOT the corotational law; the
//                                      two agree only to first order in strain.
//   kCorotational, nonlinear=false  -> linear elastic (the corotational law
//                                      linearised at rest is linear elasticity).
//
// Precision: the .frd file stores single-precision numbers with 6
// significant digits (E12.5), so nodal values are exact to ~5e-6 relative to
// each value; compare at 1e-4 (linear) / 1e-3 (nonlinear), not tighter.
// Measured with ccx 2.20: a Neo-Hookean beam run with 6 vs 50 increments
// agrees to 1.3e-5 of the largest displacement, so ccx's default Newton
// tolerances are not the limiting factor either.

#include <Eigen/Core>
#include <filesystem>
#include <map>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "softgrasp/core/error.hpp"
#include "softgrasp/fem/material.hpp"
#include "softgrasp/fem/mesh.hpp"

namespace softgrasp::validation {

/// Increment control of the single *STEP.
struct CalculixStep {
  /// Geometrically nonlinear step (*STEP, NLGEOM) with automatic
  /// incrementation. Implied for MaterialModel::kNeoHookean.
  bool nonlinear = false;
  /// Initial, minimum and maximum increment, as fractions of the step (the
  /// step period is 1). Used for nonlinear steps only; a linear step is one
  /// increment.
  double initial_increment = 0.1;
  double min_increment = 1e-5;
  double max_increment = 0.25;
  /// Maximum number of increments (*STEP, INC=).
  int max_increments = 200;
  /// Fixed increments of size initial_increment (*STATIC, DIRECT): no
  /// cutbacks, ccx fails if an increment does not converge.
  bool fixed_increments = false;
};

/// One load case on a mesh.
struct CalculixCase {
  /// Model, Young's modulus (Pa), Poisson's ratio; density (kg/m^3) is
  /// written but unused by a static step without gravity.
  fem::MaterialParams material;
  /// Nodes with all three displacement components fixed to zero: internal
  /// indices, as Scene::fixed_nodes.
  std::vector<fem::Index> fixed_nodes;
  /// Nodal forces (N) by node TAG, applied at full value at the end of the
  /// step (ramped linearly over a nonlinear step).
  std::map<fem::Tag, Eigen::Vector3d> nodal_forces;
  /// Prescribed displacements (m) by node TAG, all three components
  /// (ramped linearly over a nonlinear step). A node may not be both fixed
  /// and prescribed.
  std::map<fem::Tag, Eigen::Vector3d> prescribed_displacements;
  CalculixStep step;
};

/// Writes the input deck (`JOB.inp`) for `mesh` and `load_case`. Throws
/// core::InputError if a tag or index is not in the mesh, a node is both fixed and
/// prescribed, nothing holds the body (no fixed and no prescribed node), the
/// material is invalid (E ≤ 0, ν ∉ (-1, 0.5)), or a node tag is outside
/// ccx's range [1, 99999999]; std::filesystem errors if the file cannot be
/// written.
void write_calculix_deck(const std::filesystem::path& inp_path, const fem::TetMesh& mesh,
                         const CalculixCase& load_case);

/// Nodal results of the last increment in a .frd file.
struct CalculixResult {
  /// Displacement (m) by ccx node number (= node tag), from the last DISP
  /// block.
  std::map<fem::Tag, Eigen::Vector3d> displacements;
  /// Nodal forces (N) from the last FORC block (ccx's RF: the internal force
  /// at each node; at a fixed node, the reaction). Empty if not written.
  std::map<fem::Tag, Eigen::Vector3d> forces;
  /// Step time of the last DISP block (1 when a step completed).
  double step_time = 0.0;
  /// Number of DISP blocks in the file (increments written).
  int num_displacement_blocks = 0;
};

/// Reads an ASCII .frd file (fixed-width records: key " -1", node I10, then
/// 3 × E12.5 that may run together, e.g. "-1.23456E-01-2.34567E-02").
/// Throws core::SystemError naming the file and line if it is missing, binary,
/// truncated, has no DISP block, or a record is malformed.
[[nodiscard]] CalculixResult read_calculix_frd(const std::filesystem::path& frd_path);

/// $SOFTGRASP_CCX if set and non-empty, else "ccx".
[[nodiscard]] std::string default_calculix_executable();

/// How ccx is run.
struct CalculixRunOptions {
  /// Executable name (looked up on PATH) or path.
  std::string executable = default_calculix_executable();
  /// Threads ccx may use (OMP_NUM_THREADS, CCX_NPROC_*). Tests share 2 cores.
  int threads = 1;
  /// The run is killed and reported as failed after this long (s).
  double timeout_seconds = 300.0;
};

/// What a successful run left behind.
struct CalculixRun {
  std::filesystem::path inp;
  std::filesystem::path frd;
  /// ccx's stdout and stderr, also saved as JOB.log in the job directory.
  std::string output;
  double wall_seconds = 0.0;
};

/// Runs `EXECUTABLE -i JOB` in `job_dir` (which must contain JOB.inp; JOB is
/// a plain name without ".inp"). A stale JOB.frd is removed first. Throws
/// core::SystemError if the executable is not found, ccx exits non-zero, prints
/// "*ERROR", times out, or writes no JOB.frd; the message names the command,
/// the directory and the last lines of ccx's output.
CalculixRun run_calculix(const std::filesystem::path& job_dir, std::string_view job,
                         const CalculixRunOptions& options = {});

/// True if `options.executable` is an executable file (a path) or is found
/// on PATH. Tests use it to GTEST_SKIP when ccx is not installed.
[[nodiscard]] bool calculix_available(const CalculixRunOptions& options = {});

/// A CalculiX solution on a mesh, by internal node index.
struct CalculixSolution {
  /// Displacement (m), 3 × num_nodes, column i = internal node i.
  Eigen::Matrix3Xd displacement;
  /// ccx's RF (N), 3 × num_nodes (internal force; reactions at fixed nodes).
  Eigen::Matrix3Xd nodal_force;
  CalculixResult frd;
  CalculixRun run;
};

/// write_calculix_deck + run_calculix + read_calculix_frd in `job_dir`
/// (created if needed), then maps the results onto the mesh. Throws as those
/// do, and core::SystemError if a mesh node is missing from the results or the
/// step did not complete.
[[nodiscard]] CalculixSolution solve_with_calculix(const std::filesystem::path& job_dir, std::string_view job,
                                                   const fem::TetMesh& mesh, const CalculixCase& load_case,
                                                   const CalculixRunOptions& options = {});

/// Per-tag vectors onto a 3 × num_nodes matrix by internal index. Nodes
/// absent from `by_tag` get zero; with `require_all`, an absent node throws
/// core::SystemError. A tag not in the mesh throws core::InputError.
[[nodiscard]] Eigen::Matrix3Xd to_node_matrix(const fem::TetMesh& mesh,
                                              const std::map<fem::Tag, Eigen::Vector3d>& by_tag,
                                              bool require_all = false);

/// max over nodes i of ‖u_i − ref_i‖ / max over nodes of ‖ref_i‖: the error
/// measure of the CalculiX comparisons (relative to the largest
/// displacement). Requires equal sizes; returns ‖u − ref‖ if ref is zero.
[[nodiscard]] double relative_max_difference(const Eigen::Matrix3Xd& u, const Eigen::Matrix3Xd& reference);

}  // namespace softgrasp::validation
