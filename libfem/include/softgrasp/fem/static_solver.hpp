#pragma once
// Static (quasi-static) nonlinear equilibrium: f_int(x) = f_ext over the free
// DOFs, with nodal forces and prescribed nodal displacements. Newton's method
// with load stepping (equal increments, halved on failure and grown back
// after successes) and a backtracking line search on the residual norm.
// Failures are reported as a status, never as an exception (setup errors in
// solve_static() do throw core::InputError).
//
// The line search accepts a step by the total potential energy by default
// (LineSearch). Convergence of a load step: ‖r‖ ≤ residual_tolerance · max(‖f_ext‖,
// ‖reactions‖) (or below the round-off floor 1e-12 · E·h², h the mean edge
// length) and the last Newton correction ‖Δx‖ ≤ displacement_tolerance · ‖u‖
// (or ‖r‖ already 1000× below its tolerance, as after the one exact step of
// a linear problem). Norms are Euclidean over free DOFs; reactions are f_int
// at the constrained nodes.

#include <Eigen/Core>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "softgrasp/core/error.hpp"
#include "softgrasp/fem/fem_model.hpp"
#include "softgrasp/fem/fem_step.hpp"
#include "softgrasp/fem/fem_workspace.hpp"
#include "softgrasp/fem/material.hpp"
#include "softgrasp/fem/mesh.hpp"

namespace softgrasp::fem {

/// A force at a node (internal index), N. Dead load (fixed direction).
struct NodalForce {
  Index node = -1;
  Eigen::Vector3d force = Eigen::Vector3d::Zero();
};

/// A prescribed displacement of a node (internal index), m.
struct NodalDisplacement {
  Index node = -1;
  Eigen::Vector3d displacement = Eigen::Vector3d::Zero();
};

struct Loads {
  std::vector<NodalForce> forces;
  std::vector<NodalDisplacement> displacements;
};

/// Acceptance test of a trial step x + α Δx.
enum class LineSearch {
  /// Always the full Newton step (unless it inverts an element).
  kNone,
  /// Armijo on the total potential Π = E_int − f_ext·u, whose gradient is
  /// −r: Π(α) ≤ Π(0) − 10⁻⁴ α rᵀΔx (Δx is a descent direction, K being SPD).
  /// The default: in bending the residual norm of a good Newton step often
  /// grows (e.g. ×100 on the first step of a cantilever) while Π falls.
  kEnergy,
  /// Armijo on the residual norm: ‖r(α)‖ ≤ (1 − 10⁻⁴ α) ‖r(0)‖.
  kResidualNorm,
};

struct StaticSettings {
  /// Initial number of equal load increments (≥ 1).
  int load_steps = 1;
  /// Newton iterations allowed per load increment before it is cut.
  int max_iterations = 30;
  /// Halvings of the load increment allowed over one solve.
  int max_step_cuts = 12;
  /// Relative residual tolerance (see the header comment).
  double residual_tolerance = 1e-8;
  /// Relative displacement-increment tolerance.
  double displacement_tolerance = 1e-8;
  /// Backtracking along the Newton direction (α halved up to
  /// max_line_search times); see LineSearch.
  LineSearch line_search = LineSearch::kEnergy;
  int max_line_search = 10;
  /// Tangent of the corotational law in Newton's method. The consistent
  /// one converges quadratically; where it is not positive definite the
  /// iteration falls back to SOFA's (always SPD with the constraints).
  CorotationalTangent corotational_tangent = CorotationalTangent::kConsistent;
  /// Accept det F ≤ 0 in linear/corotational elements (never for
  /// Neo-Hookean). By default an inverted element fails the trial, which the
  /// line search and then step cutting handle.
  bool allow_inverted_elements = false;
};

enum class StaticStatus {
  kConverged,
  /// Newton did not converge even with the smallest allowed increment.
  kNotConverged,
  /// Every attempt inverted an element.
  kInvertedElement,
  /// The tangent stiffness was not positive definite (instability).
  kNotPositiveDefinite,
  /// No step length reduced the residual.
  kLineSearchFailed,
  kSolveFailed,
};

[[nodiscard]] std::string_view to_string(StaticStatus status);

/// One accepted load increment.
struct LoadStepReport {
  /// Load factor reached at the end of the increment (0..1].
  double load_factor = 0.0;
  int iterations = 0;
  /// ‖r‖ at convergence (N) and ‖r‖ / reference force.
  double residual_norm = 0.0;
  double relative_residual = 0.0;
};

struct StaticReport {
  StaticStatus status = StaticStatus::kNotConverged;
  [[nodiscard]] bool converged() const { return status == StaticStatus::kConverged; }
  std::vector<LoadStepReport> steps;
  int total_iterations = 0;
  int step_cuts = 0;
  /// Load factor of the last accepted state (1 when converged).
  double load_factor = 0.0;
  /// Final ‖r‖ (N) and relative residual of the last accepted state.
  double residual_norm = 0.0;
  double relative_residual = 0.0;
  /// Human-readable summary (why it failed, where).
  std::string message;
};

/// Reusable Newton solver for one Model (buffers allocated once). It keeps
/// the external forces currently applied, so successive solves continue from
/// the last equilibrium (as a simulator moving its boundary does).
class StaticSolver {
 public:
  explicit StaticSolver(const Model& model);

  /// From the current state (ws.positions(), applied_forces()) to
  /// equilibrium under `forces` (N, 3 × num_nodes; columns of constrained
  /// nodes are ignored) with every constrained node at rest +
  /// `constrained_displacements` (m, 3 × num_nodes; only constrained columns
  /// are read). Loads are interpolated linearly from the current state. On
  /// failure ws holds the last accepted (equilibrium) state and
  /// applied_forces() its forces.
  StaticReport solve(const Model& model, Workspace& ws, const Eigen::Matrix3Xd& forces,
                     const Eigen::Matrix3Xd& constrained_displacements, const StaticSettings& settings = {});

  /// External forces of the current state (N).
  [[nodiscard]] const Eigen::Matrix3Xd& applied_forces() const { return applied_forces_; }

 private:
  struct NewtonOutcome {
    StaticStatus status = StaticStatus::kNotConverged;
    int iterations = 0;
    double residual_norm = 0.0;
    double relative_residual = 0.0;
  };
  NewtonOutcome newton(const Model& model, Workspace& ws, const StaticSettings& settings);
  double residual(const Model& model, const Workspace& ws, double& reference);
  [[nodiscard]] double potential(const Model& model, const Workspace& ws) const;
  [[nodiscard]] bool trial_valid(StepStatus s, const Workspace& ws, const StaticSettings& settings) const;

  const Model* model_;
  Eigen::Matrix3Xd applied_forces_;
  Eigen::Matrix3Xd target_forces_;
  Eigen::Matrix3Xd start_positions_;
  Eigen::Matrix3Xd step_backup_;
  Eigen::Matrix3Xd iterate_;
  Eigen::VectorXd r_;
  Eigen::VectorXd dx_;
  Eigen::VectorXd scratch_;
};

/// Result of solve_static(): the report plus the displacement of every node
/// (m, 3 × num_nodes; 0 at fixed nodes, the prescribed value at prescribed
/// ones), at the last accepted load factor if it did not converge.
struct StaticResult : StaticReport {
  Eigen::Matrix3Xd displacement;
};

/// One-call static solve for the CLI and the CalculiX comparison: builds a
/// Model (constrained = fixed_nodes ∪ prescribed-displacement nodes) and a
/// Workspace, and solves from rest. Throws core::InputError for invalid input (a
/// node index out of range, a force on a fixed or prescribed node, a node
/// both fixed and prescribed or prescribed twice, non-finite values, bad
/// material, rigid-body motion not removed); solver failures are statuses.
[[nodiscard]] StaticResult solve_static(const TetMesh& mesh, const MaterialParams& material,
                                        std::span<const Index> fixed_nodes, const Loads& loads,
                                        const StaticSettings& settings = {});

}  // namespace softgrasp::fem
