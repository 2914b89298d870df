#pragma once
// Constraint-space compliance and the deformation Jacobian (paper eqs. 4–9).
//
// A point set maps positions to 3 coordinates per point: δ_p = Σ_k w_k x_{n_k}
// (one weight for a node, three barycentric weights for a point on a surface
// triangle); stacked, δ = H x with H of 3·n_points rows. With K(x) the
// tangent stiffness over the free DOFs (constrained nodes eliminated) and H
// restricted to the free DOFs:
//   W_ij = H_i K⁻¹ H_jᵀ          (i, j ∈ {f, g}: features, grasps)
//   J    = W_fg W_gg⁻¹            (3 n_f × 3 n_g), Δδ_f = J Δδ_g   (8)
//   x_{k+1} = x_k + K⁻¹ H_gᵀ Δλ_g                                  (9)
// One factorisation of K, then 3·n_g solves K X = H_gᵀ in one multi-column
// supernodal solve (right-hand sides stored transposed, Xᵀ: the 3·n_g
// values of each DOF contiguous); W_gg = H_g X, W_fg = H_f X; the Cholesky
// factor of W_gg (LAPACK dpotrf, preallocated) gives J by two triangular
// solves; X is kept for (9).

#include <Eigen/Core>
#include <array>
#include <span>
#include <vector>

#include "softgrasp/core/error.hpp"
#include "softgrasp/fem/fem_model.hpp"
#include "softgrasp/fem/fem_step.hpp"
#include "softgrasp/fem/fem_workspace.hpp"
#include "softgrasp/fem/surface.hpp"

namespace softgrasp::fem {

/// One row-triple of H: δ = Σ_k weights[k] · x_{nodes[k]} over the entries
/// with nodes[k] ≥ 0.
struct ConstraintPoint {
  std::array<Index, 3> nodes{-1, -1, -1};
  std::array<double, 3> weights{0.0, 0.0, 0.0};

  /// The point at a node (weight 1).
  [[nodiscard]] static ConstraintPoint at_node(Index node) { return {{node, -1, -1}, {1.0, 0.0, 0.0}}; }
  /// A barycentric point on a surface triangle.
  [[nodiscard]] static ConstraintPoint on_surface(const SurfacePoint& p) {
    return {{p.nodes[0], p.nodes[1], p.nodes[2]}, {p.barycentric[0], p.barycentric[1], p.barycentric[2]}};
  }
  /// Its position at nodal positions x (m).
  [[nodiscard]] Eigen::Vector3d position(const Eigen::Matrix3Xd& x) const {
    Eigen::Vector3d p = Eigen::Vector3d::Zero();
    for (std::size_t k = 0; k < 3; ++k) {
      if (nodes[k] >= 0) p += weights[k] * x.col(nodes[k]);
    }
    return p;
  }
};

struct ComplianceOptions {
  /// Keep X = K⁻¹ H_gᵀ at every DOF (then eq. 9 is one matrix-vector
  /// product). If false the backward substitution only visits the
  /// elimination-tree ancestors of the feature and grasp DOFs (what W needs),
  /// and eq. 9 runs its own single right-hand-side solve; cheaper when eq. 9
  /// is not applied every step (grasp planning over many candidates).
  bool full_response = true;
};

class Compliance {
 public:
  /// Sets up H_f, H_g and every buffer for `model`, and sizes the solver
  /// workspace of `ws` for 3·n_g right-hand sides (ws must hold a valid
  /// factorisation, as a fresh Workspace does). Throws core::InputError if a point
  /// refers to a node out of range, has no node with a non-zero finite
  /// weight, if there are no grasp points, or if a grasp point has weight on
  /// a constrained node (a grasp point must be able to move).
  Compliance(const Model& model, Workspace& ws, std::vector<ConstraintPoint> features,
             std::vector<ConstraintPoint> grasps, const ComplianceOptions& options = {});

  /// From the factorisation held by ws: X = K⁻¹ H_gᵀ, W_gg, W_fg, W_gg⁻¹,
  /// J. Allocation-free. kFactorizationFailed if ws has no valid
  /// factorisation; kComplianceNotPositiveDefinite if W_gg is not SPD.
  [[nodiscard]] StepStatus compute(const Model& model, Workspace& ws) noexcept;

  /// Eq. 9 with the X of the last compute(): x ← x + K⁻¹ H_gᵀ Δλ_g.
  /// `delta_lambda` has 3·n_g entries (N), else kInvalidArgument.
  /// Allocation-free.
  [[nodiscard]] StepStatus apply_force_increment(
      const Model& model, Workspace& ws, const Eigen::Ref<const Eigen::VectorXd>& delta_lambda) noexcept;
  /// Position control of the grasp points: Δλ_g = W_gg⁻¹ Δδ_g (Δδ_g in m,
  /// 3·n_g entries), then eq. 9. The grasp points then move by Δδ_g and the
  /// features by J Δδ_g (to first order). Allocation-free.
  [[nodiscard]] StepStatus apply_grasp_displacement(
      const Model& model, Workspace& ws, const Eigen::Ref<const Eigen::VectorXd>& delta_grasp) noexcept;

  [[nodiscard]] int num_features() const { return static_cast<int>(features_.size()); }
  [[nodiscard]] int num_grasps() const { return static_cast<int>(grasps_.size()); }
  [[nodiscard]] const std::vector<ConstraintPoint>& features() const { return features_; }
  [[nodiscard]] const std::vector<ConstraintPoint>& grasps() const { return grasps_; }

  /// W_fg (m/N), 3 n_f × 3 n_g.
  [[nodiscard]] const Eigen::MatrixXd& w_fg() const { return w_fg_; }
  /// W_gg (m/N), 3 n_g × 3 n_g, symmetric positive definite.
  [[nodiscard]] const Eigen::MatrixXd& w_gg() const { return w_gg_; }
  /// Lower Cholesky factor of W_gg (√(m/N)); entries above the diagonal are
  /// unspecified.
  [[nodiscard]] const Eigen::MatrixXd& w_gg_cholesky() const { return w_gg_chol_; }
  /// J = W_fg W_gg⁻¹ (dimensionless), 3 n_f × 3 n_g.
  [[nodiscard]] const Eigen::MatrixXd& jacobian() const { return jacobian_; }
  /// Xᵀ with X = K⁻¹ H_gᵀ (m/N): column j (a DOF of the model) holds row j of
  /// X in its first 3·n_g entries (the rest is padding). Complete only with
  /// ComplianceOptions::full_response; otherwise valid at feature and grasp
  /// DOFs only.
  [[nodiscard]] const Eigen::MatrixXd& grasp_response_transposed() const { return response_t_; }
  /// x = W_gg⁻¹ b for 3·n_g-vectors, from the last compute(). Allocation-free.
  [[nodiscard]] StepStatus solve_grasp_compliance(const Eigen::Ref<const Eigen::VectorXd>& b,
                                                  Eigen::Ref<Eigen::VectorXd> x) const noexcept;
  /// Δλ of the last apply_* call (N).
  [[nodiscard]] const Eigen::VectorXd& last_force_increment() const { return delta_lambda_; }

  /// δ for a point set at the current positions (3 per point, m). Allocation-free.
  void feature_positions(const Workspace& ws, Eigen::Ref<Eigen::VectorXd> out) const noexcept;
  void grasp_positions(const Workspace& ws, Eigen::Ref<Eigen::VectorXd> out) const noexcept;

 private:
  StepStatus apply_current_increment(const Model& model, Workspace& ws) noexcept;

  const Model* model_;
  std::vector<ConstraintPoint> features_;
  std::vector<ConstraintPoint> grasps_;
  struct RhsEntry {
    int row;  // 0..3 n_g − 1
    int dof;  // DOF of the model
    double weight;
  };
  std::vector<RhsEntry> rhs_entries_;  // the non-zeros of H_gᵀ
  Eigen::MatrixXd response_t_;         // padded 3 n_g × num_dofs: Bᵀ in, Xᵀ out
  Eigen::MatrixXd w_fg_;
  Eigen::MatrixXd w_gg_;
  Eigen::MatrixXd w_gg_chol_;
  Eigen::MatrixXd jacobian_;
  bool valid_ = false;
  ComplianceOptions options_;
  CholmodSolver::Plan plan_;         // forward: grasp DOFs; backward: all or feature/grasp DOFs
  CholmodSolver::Plan update_plan_;  // forward: grasp DOFs; backward: all (eq. 9 without full response)
  Eigen::MatrixXd update_rhs_t_;     // 8 × num_dofs
  Eigen::VectorXd delta_lambda_;
  Eigen::VectorXd delta_x_;
};

/// The control-step kernel run by the loop thread each tick: assemble at the
/// current positions (element rotations, K values, f_int) → numeric
/// refactorisation → W_fg, W_gg (3·n_g solves) → J. Allocation-free after
/// setup; returns the first failing stage's status.
[[nodiscard]] StepStatus control_step(const Model& model, Workspace& ws, Compliance& compliance) noexcept;

}  // namespace softgrasp::fem
