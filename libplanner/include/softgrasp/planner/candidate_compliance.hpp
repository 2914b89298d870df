#pragma once
// Constraint-space compliance of every candidate grasp point at once, from
// one factorisation of K (paper eqs. 4–6, 10; NOTES.md):
//
//   W_fc = H_f K⁻¹ H_cᵀ   (3 n_f × 3 n_c, m/N)   features ← forces at candidates
//   W_cc = H_c K⁻¹ H_cᵀ   (3 n_c × 3 n_c, m/N)   candidates ← forces at candidates
//
// With only a subset S of the candidates grasped, the others are free and
// carry no force, so W_fS is the column sub-block of W_fc (3 columns per
// candidate) and W_SS the sub-block of W_cc: one factorisation and 3 n_c
// solves serve every subset the selection evaluates.
//
// Model/Workspace style: the constructor builds the Model (the scene's mesh
// and material, constrained nodes = the scene's fixed nodes), the Workspace
// (CHOLMOD symbolic analysis) and the solve buffers, and throws; compute()
// allocates nothing and returns a status.

#include <Eigen/Core>
#include <memory>
#include <span>
#include <vector>

#include "softgrasp/core/error.hpp"
#include "softgrasp/fem/compliance.hpp"
#include "softgrasp/fem/fem_model.hpp"
#include "softgrasp/fem/fem_step.hpp"
#include "softgrasp/fem/fem_workspace.hpp"
#include "softgrasp/fem/material.hpp"
#include "softgrasp/fem/scene.hpp"

namespace softgrasp::planner {

class CandidateCompliance {
 public:
  /// `features`: the H_f rows (a FeatureTarget's constraint_points());
  /// `candidates`: internal node indices of the candidate grasp points
  /// (empty: scene.candidate_nodes). `material`: the controller's law
  /// (default: the scene's). Throws core::InputError for no candidate, a
  /// repeated candidate, a candidate out of range or on a fixed node, no
  /// feature; core::InputError from the model (bad material, rigid motion
  /// left).
  CandidateCompliance(const fem::Scene& scene, std::vector<fem::ConstraintPoint> features,
                      std::span<const fem::Index> candidates = {});
  CandidateCompliance(const fem::Scene& scene, const fem::MaterialParams& material,
                      std::vector<fem::ConstraintPoint> features,
                      std::span<const fem::Index> candidates = {});
  CandidateCompliance(CandidateCompliance&&) noexcept;
  CandidateCompliance& operator=(CandidateCompliance&&) noexcept;
  ~CandidateCompliance();

  /// At nodal positions `x` (3 × num_nodes, m; the fixed nodes' columns
  /// must be at rest): assemble K(x), refactorise, 3 n_c solves, W_fc and
  /// W_cc. Allocation-free; kInvalidArgument for a wrong size.
  [[nodiscard]] fem::StepStatus compute(const Eigen::Matrix3Xd& x) noexcept;
  /// The same at the rest positions.
  [[nodiscard]] fem::StepStatus compute_at_rest() noexcept;
  /// The secant compliance between rest and the configuration `x_target`
  /// (target_configuration.hpp): W = ½ (W(rest) + W(x_target)), for W_fc
  /// and W_cc; positions() is then rest. Two refactorisations.
  /// Allocation-free; the status of the first step that failed.
  [[nodiscard]] fem::StepStatus compute_secant(const Eigen::Matrix3Xd& x_target) noexcept;

  /// W_fc (m/N), 3 n_f × 3 n_c: column block c is the response of the
  /// features to a unit force (x, y, z) at candidate c (the secant one
  /// after compute_secant()).
  [[nodiscard]] const Eigen::MatrixXd& w_fc() const { return secant_ ? secant_fc_ : compliance_->w_fg(); }
  /// W_cc (m/N), 3 n_c × 3 n_c.
  [[nodiscard]] const Eigen::MatrixXd& w_cc() const { return secant_ ? secant_cc_ : compliance_->w_gg(); }
  /// True after compute_secant(), false after compute() / compute_at_rest().
  [[nodiscard]] bool is_secant() const { return secant_; }

  [[nodiscard]] int num_candidates() const { return static_cast<int>(candidates_.size()); }
  [[nodiscard]] int num_features() const { return compliance_->num_features(); }
  /// Internal node indices of the candidates, in column-block order.
  [[nodiscard]] const std::vector<fem::Index>& candidates() const { return candidates_; }
  /// Positions of the last compute() (m).
  [[nodiscard]] const Eigen::Matrix3Xd& positions() const { return workspace_->positions(); }
  [[nodiscard]] const fem::Model& model() const { return *model_; }

  /// Wall time of the constructor (model, symbolic analysis, buffers) and
  /// of the last compute() (ms).
  [[nodiscard]] double setup_ms() const { return setup_ms_; }
  [[nodiscard]] double compute_ms() const { return compute_ms_; }

 private:
  std::vector<fem::Index> candidates_;
  std::unique_ptr<fem::Model> model_;
  std::unique_ptr<fem::Workspace> workspace_;
  std::unique_ptr<fem::Compliance> compliance_;
  Eigen::MatrixXd secant_fc_, secant_cc_;
  bool secant_ = false;
  double setup_ms_ = 0.0;
  double compute_ms_ = 0.0;
};

/// Checks a list of grasp nodes (internal indices) against a scene: at
/// least one, in range, distinct, not fixed. `what` names the input in the
/// message (e.g. "--grasp"). Throws core::InputError naming the node's tag.
void check_grasp_nodes(const fem::Scene& scene, std::span<const fem::Index> nodes, std::string_view what);

}  // namespace softgrasp::planner
