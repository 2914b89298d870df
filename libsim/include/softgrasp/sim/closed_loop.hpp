#pragma once
// Closed-loop manipulation in simulation: the paper's control (eq. 8 and a
// small QP per step) driving a forward nonlinear FEM "world" whose material
// may differ from the controller's model — the validation protocol of §5.2
// as a library function (docs/planner.md, "Closed loop").
//
// Each step k:
//   1. the world's feature positions δ_f (what a camera would observe);
//      e_f,k = ‖δ_f − δ_f^r‖² is recorded; stop if the rule below says so;
//   2. the controller, at its model's current configuration x_k: K(x_k),
//      refactorisation, W_fg, W_gg, J = W_fg W_gg⁻¹ (eq. 8);
//   3. the QP  min_u ‖J u − (δ_f^r − δ_f)‖² + ρ ‖u‖²
//              s.t. |u_i| ≤ step_bound, |t_i + u_i| ≤ max_travel
//      (u = Δδ_g, t = the grasp travel so far): control::ControlLaw, the
//      daemon loop's law, with the cell's extra limits switched off
//      (law_settings());
//   4. the controller updates its model by eq. 9, x_{k+1} = x_k + K⁻¹ H_gᵀ
//      W_gg⁻¹ u (the paper's update: the model is propagated, not reset to
//      the world, which a real controller cannot see inside), or — as an
//      oracle option — takes the world's positions after step 5;
//   5. the world moves its grasp nodes (prescribed displacements) by u and
//      re-solves its static equilibrium (Newton, from the last one).
// Stop (checked at step 1): e_s ≤ converged_mean_error (kConverged); the
// best e_f has improved by less than `tolerance` (relative) over the last
// `window` steps (kStalled); max_steps reached (kMaxSteps); a failed world
// solve (kWorldFailed) or controller step (kControllerFailed).
//
// GraspController is the per-step controller in Model/Workspace style: its
// constructor allocates and throws core::InputError, step() and
// propagate() allocate nothing and return statuses. TissueWorld is the
// simulator side (it may allocate: it is not the controller).

#include <Eigen/Core>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "softgrasp/cloud/chamfer.hpp"
#include "softgrasp/control/control_law.hpp"
#include "softgrasp/core/error.hpp"
#include "softgrasp/fem/compliance.hpp"
#include "softgrasp/fem/fem_model.hpp"
#include "softgrasp/fem/fem_workspace.hpp"
#include "softgrasp/fem/material.hpp"
#include "softgrasp/fem/scene.hpp"
#include "softgrasp/fem/static_solver.hpp"
#include "softgrasp/planner/targets.hpp"
#include "softgrasp/qp/settings.hpp"
#include "softgrasp/qp/status.hpp"
#include "softgrasp/sim/controller_update.hpp"

namespace softgrasp::sim {

/// The controller's settings; law_settings() says how they configure the
/// control law.
struct ControllerSettings {
  /// Largest grasp motion per step and axis (m), |Δδ_g,i| ≤ step_bound;
  /// 0: a quarter of the mesh's mean edge length (5 mm on the liver).
  double step_bound = 0.0;
  /// ρ, the weight of ‖Δδ_g‖² (dimensionless: J is). Damps steps along
  /// directions J barely sees; no bias at the fixed point (it penalises the
  /// increment, not the travel).
  double damping = 1e-3;
  /// Workspace bound: |δ_g,i − δ_g,i(0)| ≤ max_travel (m); 0: none.
  double max_travel = 0.0;
  qp::Settings qp{};
};

enum class ControlStatus {
  kOk,
  /// Assembly, factorisation or the compliance of the controller's model failed.
  kModelFailed,
  /// The step QP was not solved.
  kQpFailed,
  /// A vector of the wrong size.
  kInvalidArgument,
};

[[nodiscard]] std::string_view to_string(ControlStatus status);

class GraspController {
 public:
  /// The controller's model: `mesh`, `material` (the paper's controller:
  /// corotational), constrained = `fixed_nodes`; `features` as H_f rows;
  /// `grasp_nodes` (internal indices) as H_g. Throws core::InputError /
  /// core::InputError (a grasp on a fixed node, bad material, ...).
  GraspController(const fem::TetMesh& mesh, const fem::MaterialParams& material,
                  std::span<const fem::Index> fixed_nodes, std::vector<fem::ConstraintPoint> features,
                  std::span<const fem::Index> grasp_nodes, const ControllerSettings& settings = {});
  GraspController(GraspController&&) noexcept;
  GraspController& operator=(GraspController&&) noexcept;
  ~GraspController();

  /// Steps 2–3: J at the model's configuration and the QP for Δδ_g from the
  /// observed feature positions and their targets (3 n_f each, m). The
  /// result is delta_grasp(). Allocation-free.
  [[nodiscard]] ControlStatus step(const Eigen::Ref<const Eigen::VectorXd>& observed,
                                   const Eigen::Ref<const Eigen::VectorXd>& target) noexcept;
  /// Step 4 (eq. 9): the model's grasp points move by delta_grasp().
  /// Allocation-free. Also adds delta_grasp() to grasp_travel().
  [[nodiscard]] ControlStatus propagate() noexcept;
  /// Oracle update: the model takes these positions (3 × num_nodes, m), and
  /// grasp_travel() advances by delta_grasp(). Allocation-free.
  [[nodiscard]] ControlStatus sync(const Eigen::Matrix3Xd& positions) noexcept;
  /// Back to rest, zero travel, cold QP.
  void reset() noexcept;

  /// Δδ_g of the last step (m), 3 n_g.
  [[nodiscard]] const Eigen::VectorXd& delta_grasp() const { return law_.result().step; }
  /// δ_g − δ_g(0) (m), 3 n_g.
  [[nodiscard]] const Eigen::VectorXd& grasp_travel() const { return grasp_.travel; }
  /// J of the last step (3 n_f × 3 n_g).
  [[nodiscard]] const Eigen::MatrixXd& jacobian() const { return compliance_->jacobian(); }
  /// ‖J Δδ_g − (δ_f^r − δ_f)‖² of the last step (m²): the linear prediction.
  [[nodiscard]] double predicted_error() const { return predicted_error_; }
  /// Status of the last fem step (for kModelFailed) and QP (for kQpFailed).
  [[nodiscard]] fem::StepStatus model_status() const { return model_status_; }
  [[nodiscard]] qp::Status qp_status() const { return law_.result().qp_status; }
  [[nodiscard]] double step_bound() const { return law_.limits().step_m; }
  /// Changes the per-step bound for the next steps (m, > 0; the closed
  /// loop's adaptive option). Allocation-free.
  void set_step_bound(double bound) noexcept;
  [[nodiscard]] int num_grasps() const { return compliance_->num_grasps(); }
  [[nodiscard]] int num_features() const { return compliance_->num_features(); }
  [[nodiscard]] const fem::Model& model() const { return *model_; }
  [[nodiscard]] const Eigen::Matrix3Xd& positions() const { return workspace_->positions(); }

 private:
  std::unique_ptr<fem::Model> model_;
  std::unique_ptr<fem::Workspace> workspace_;
  std::unique_ptr<fem::Compliance> compliance_;
  control::ControlLaw law_;    // the step QP (libcontrol), as the daemon's loop runs it
  control::GraspState grasp_;  // travel since rest (the law's displacement box)
  Eigen::VectorXd error_;      // δ_f^r − δ_f
  Eigen::VectorXd residual_;
  double predicted_error_ = 0.0;
  fem::StepStatus model_status_ = fem::StepStatus::kOk;
};

/// How the controller's settings configure the control law: the paper's
/// step QP, a per-axis step box and the optional travel box; the cell's
/// safety limits (workspace box, norm and grasp-force scaling) are off.
[[nodiscard]] control::Settings law_settings(const ControllerSettings& settings);

/// The simulated tissue: a forward nonlinear FEM whose constrained nodes
/// are the fixed nodes and the grasp nodes (moved by prescribed
/// displacements), solved to static equilibrium after each move.
class TissueWorld {
 public:
  TissueWorld(const fem::TetMesh& mesh, const fem::MaterialParams& material,
              std::span<const fem::Index> fixed_nodes, std::span<const fem::Index> grasp_nodes,
              const fem::StaticSettings& settings = {});
  TissueWorld(TissueWorld&&) noexcept;
  TissueWorld& operator=(TissueWorld&&) noexcept;
  ~TissueWorld();

  /// Moves every grasp node by its 3 entries of `delta` (m) and re-solves.
  fem::StaticReport move_grasps(const Eigen::Ref<const Eigen::VectorXd>& delta);
  /// Nodal positions of the current equilibrium (m).
  [[nodiscard]] const Eigen::Matrix3Xd& positions() const { return workspace_->positions(); }
  /// δ for points at the current positions (3 per point, m).
  void point_positions(std::span<const fem::ConstraintPoint> points, Eigen::Ref<Eigen::VectorXd> out) const;
  /// Total prescribed displacement of each grasp node (m), 3 n_g.
  [[nodiscard]] const Eigen::VectorXd& grasp_displacement() const { return grasp_displacement_; }
  [[nodiscard]] int newton_iterations() const { return newton_iterations_; }
  [[nodiscard]] const fem::Model& model() const { return *model_; }

 private:
  std::vector<fem::Index> grasp_nodes_;
  std::unique_ptr<fem::Model> model_;
  std::unique_ptr<fem::Workspace> workspace_;
  std::unique_ptr<fem::StaticSolver> solver_;
  fem::StaticSettings settings_;
  Eigen::Matrix3Xd forces_;
  Eigen::Matrix3Xd prescribed_;
  Eigen::VectorXd grasp_displacement_;
  int newton_iterations_ = 0;
};

enum class LoopStop { kConverged, kStalled, kMaxSteps, kWorldFailed, kControllerFailed };

[[nodiscard]] std::string_view to_string(LoopStop stop);

struct ClosedLoopOptions {
  /// The world's law and a stiffness offset: world E = scale × the scene's
  /// E (ν and density as the scene's). Default: Neo-Hookean, same E — the
  /// controller (the scene's law, corotational) never sees its own model.
  fem::MaterialModel world_material = fem::MaterialModel::kNeoHookean;
  double world_stiffness_scale = 1.0;
  ControllerUpdate update = ControllerUpdate::kModelPropagation;
  ControllerSettings controller{};
  /// Step limit (≥ 1).
  int max_steps = 100;
  /// Stalled: best e_f improved by less than `tolerance` × itself over the
  /// last `window` steps (window ≥ 1, tolerance ≥ 0).
  int window = 5;
  double tolerance = 1e-3;
  /// Converged: e_s = e_f / n_f ≤ this (m²); 1e-10 m² = 10 µm rms per feature.
  double converged_mean_error = 1e-10;
  /// Settings of the world's Newton solves.
  fem::StaticSettings world{};
  /// Adaptive step bound (not the paper's control; off by default): each
  /// time e_f rises over a step the per-step bound is halved, down to
  /// 1/64 of the initial one. A fixed bound lets the linear step overshoot
  /// on small targets (docs/bench/planner.md, "Tissue").
  bool adaptive_step = false;
};

struct ClosedLoopResult {
  std::vector<fem::Index> grasp_nodes;
  std::vector<fem::Tag> grasp_tags;
  /// e_f at every observation, from the initial state to the terminal one (m²).
  std::vector<double> error_history;
  /// e_f at the start and at the end (m²); e_s = e_f / n_f (eq. 15).
  double initial_error = 0.0;
  double terminal_error = 0.0;
  double terminal_mean_error = 0.0;
  /// Lowest e_f seen (m²) and at which step.
  double best_error = 0.0;
  int best_step = 0;
  int num_features = 0;
  /// Chamfer distance to the target shape at the start and the end (m):
  /// world surface ↔ target cloud if one was given, else world feature
  /// points ↔ target feature points.
  cloud::ChamferResult chamfer_initial;
  cloud::ChamferResult chamfer_terminal;
  bool chamfer_against_cloud = false;
  /// Control steps taken (grasp moves), and how often the adaptive option
  /// halved the step bound.
  int steps = 0;
  int step_bound_cuts = 0;
  LoopStop stop = LoopStop::kMaxSteps;
  std::string message;
  /// Total grasp travel (m), 3 n_g.
  Eigen::VectorXd grasp_travel;
  /// World nodal positions at the end (m).
  Eigen::Matrix3Xd final_positions;
  /// Wall times (ms): everything, the controller's steps, the world's solves.
  double elapsed_ms = 0.0;
  double controller_ms = 0.0;
  double world_ms = 0.0;
  int world_newton_iterations = 0;
};

/// Runs the loop from rest with the grasp at `grasp_nodes` (internal
/// indices) towards `target` (its target positions δ_f^r; its feature
/// points are observed in the world). `target_cloud` (3 × n, m, mesh frame),
/// if given, is the target shape for the Chamfer figures. Throws
/// core::InputError for bad input (grasp nodes fixed, repeated or out of range,
/// bad options); failures during the run are LoopStop values.
[[nodiscard]] ClosedLoopResult simulate_closed_loop(const fem::Scene& scene,
                                                    const planner::FeatureTarget& target,
                                                    std::span<const fem::Index> grasp_nodes,
                                                    const ClosedLoopOptions& options = {},
                                                    const Eigen::Matrix3Xd* target_cloud = nullptr);

/// Parses a comma-separated list of mesh node tags ("123" or "123,456")
/// into internal indices; `what` names the input in messages. Throws
/// core::InputError for a non-integer, an unknown tag, or a fixed or repeated node.
[[nodiscard]] std::vector<fem::Index> parse_grasp_tags(const fem::Scene& scene, std::string_view text,
                                                       std::string_view what = "--grasp");

}  // namespace softgrasp::sim
