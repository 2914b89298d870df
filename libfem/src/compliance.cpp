#include "softgrasp/fem/compliance.hpp"

#include <fmt/format.h>

#include <cmath>
#include <string>

#include "dense_blas.hpp"
#include "softgrasp/core/error.hpp"

namespace softgrasp::fem {
namespace {

void check_points(const Model& model, const std::vector<ConstraintPoint>& points, const char* what,
                  bool must_be_free) {
  const TetMesh& mesh = model.mesh();
  const std::string source = mesh.source.empty() ? std::string("mesh") : mesh.source;
  for (std::size_t p = 0; p < points.size(); ++p) {
    bool any = false;
    for (std::size_t k = 0; k < 3; ++k) {
      const Index node = points[p].nodes[k];
      const double w = points[p].weights[k];
      if (node < 0) continue;
      if (node >= model.num_nodes()) {
        throw core::InputError(fmt::format("{}: {} point {} refers to node index {} (the mesh has {} nodes)",
                                           source, what, p, node, model.num_nodes()));
      }
      if (!std::isfinite(w)) {
        throw core::InputError(fmt::format("{}: {} point {} has a non-finite weight", source, what, p));
      }
      if (w == 0.0) continue;
      any = true;
      if (must_be_free && model.is_constrained(node)) {
        const Tag tag = static_cast<std::size_t>(node) < mesh.node_tags.size()
                            ? mesh.node_tags[static_cast<std::size_t>(node)]
                            : static_cast<Tag>(node + 1);
        throw core::InputError(
            fmt::format("{}: {} point {} lies on node {} (tag {}), which is fixed or has a prescribed "
                        "displacement; a grasp "
                        "point must be free to move",
                        source, what, p, node, tag));
      }
    }
    if (!any)
      throw core::InputError(
          fmt::format("{}: {} point {} has no node with a non-zero weight", source, what, p));
  }
}

// Rows 3p..3p+2 of out = H_p X, from Xᵀ (column j = row j of X).
void gather_rows(const Model& model, const std::vector<ConstraintPoint>& points, const Eigen::MatrixXd& xt,
                 Eigen::MatrixXd& out) {
  out.setZero();
  const Eigen::Index m = out.cols();
  for (std::size_t p = 0; p < points.size(); ++p) {
    for (std::size_t k = 0; k < 3; ++k) {
      const Index node = points[p].nodes[k];
      if (node < 0 || points[p].weights[k] == 0.0) continue;
      const int dof = model.dof(node);
      if (dof < 0) continue;  // constrained: δ does not move with the DOFs
      for (int d = 0; d < 3; ++d) {
        out.row(static_cast<Eigen::Index>(3 * p) + d) +=
            points[p].weights[k] * xt.col(dof + d).head(m).transpose();
      }
    }
  }
}

void point_positions(const std::vector<ConstraintPoint>& points, const Eigen::Matrix3Xd& x,
                     Eigen::Ref<Eigen::VectorXd> out) {
  for (std::size_t p = 0; p < points.size(); ++p) {
    out.segment<3>(static_cast<Eigen::Index>(3 * p)) = points[p].position(x);
  }
}

}  // namespace

Compliance::Compliance(const Model& model, Workspace& ws, std::vector<ConstraintPoint> features,
                       std::vector<ConstraintPoint> grasps, const ComplianceOptions& options)
    : model_(&model), features_(std::move(features)), grasps_(std::move(grasps)), options_(options) {
  if (&ws.model() != &model) throw core::InputError("Compliance: the workspace belongs to another model");
  if (grasps_.empty()) throw core::InputError("Compliance: at least one grasp point is needed");
  check_points(model, features_, "feature", false);
  check_points(model, grasps_, "grasp", true);
  const Eigen::Index n = model.num_dofs();
  const Eigen::Index ng = 3 * static_cast<Eigen::Index>(grasps_.size());
  const Eigen::Index nf = 3 * static_cast<Eigen::Index>(features_.size());
  for (std::size_t p = 0; p < grasps_.size(); ++p) {
    for (std::size_t k = 0; k < 3; ++k) {
      const Index node = grasps_[p].nodes[k];
      if (node < 0 || grasps_[p].weights[k] == 0.0) continue;
      for (int d = 0; d < 3; ++d) {
        rhs_entries_.push_back({static_cast<int>(3 * p) + d, model.dof(node) + d, grasps_[p].weights[k]});
      }
    }
  }
  response_t_ = Eigen::MatrixXd::Zero(padded_rhs_count(static_cast<int>(ng)), n);
  w_fg_ = Eigen::MatrixXd::Zero(nf, ng);
  w_gg_ = Eigen::MatrixXd::Zero(ng, ng);
  w_gg_chol_ = Eigen::MatrixXd::Zero(ng, ng);
  jacobian_ = Eigen::MatrixXd::Zero(nf, ng);
  delta_lambda_ = Eigen::VectorXd::Zero(ng);
  delta_x_ = Eigen::VectorXd::Zero(n);
  if (!detail::blas().complete()) throw core::InputError("Compliance: BLAS/LAPACK not found in the process");
  ws.solver().prepare_solve(static_cast<int>(ng));
  // Which supernodes the solves visit: the right-hand sides live at the grasp
  // DOFs only, so the forward substitution can skip everything that is not
  // an elimination-tree ancestor of one of them (exactly: Y is zero there).
  std::vector<int> rhs_dofs;
  for (const RhsEntry& e : rhs_entries_) rhs_dofs.push_back(e.dof);
  std::vector<int> result_dofs;
  if (!options_.full_response) {
    for (const auto* set : {&grasps_, &features_}) {
      for (const ConstraintPoint& p : *set) {
        for (std::size_t k = 0; k < 3; ++k) {
          if (p.nodes[k] < 0 || p.weights[k] == 0.0 || model.dof(p.nodes[k]) < 0) continue;
          for (int d = 0; d < 3; ++d) result_dofs.push_back(model.dof(p.nodes[k]) + d);
        }
      }
    }
    update_plan_ = ws.solver().plan(rhs_dofs, {});
    update_rhs_t_ = Eigen::MatrixXd::Zero(padded_rhs_count(1), n);
    ws.solver().prepare_solve(1);
  }
  plan_ = ws.solver().plan(rhs_dofs, result_dofs);
}

StepStatus Compliance::compute(const Model& model, Workspace& ws) noexcept {
  valid_ = false;
  if (&model != model_ || &ws.model() != model_) return StepStatus::kWrongModel;
  if (!ws.solver().is_factorized()) return StepStatus::kFactorizationFailed;
  // Bᵀ = H_g (padded rows stay zero), solved in place into Xᵀ.
  response_t_.setZero();
  for (const RhsEntry& e : rhs_entries_) response_t_(e.row, e.dof) += e.weight;
  if (!ws.solver().solve_transposed(response_t_.data(), static_cast<int>(response_t_.rows()), plan_)) {
    return StepStatus::kSolveFailed;
  }
  gather_rows(model, grasps_, response_t_, w_gg_);
  gather_rows(model, features_, response_t_, w_fg_);
  // W_gg = C Cᵀ; J = W_fg C⁻ᵀ C⁻¹.
  const detail::Blas& f = detail::blas();
  const int m = static_cast<int>(w_gg_.rows());
  w_gg_chol_ = w_gg_;
  int info = 0;
  f.dpotrf("L", &m, w_gg_chol_.data(), &m, &info, 1);
  if (info != 0) return StepStatus::kComplianceNotPositiveDefinite;
  jacobian_ = w_fg_;
  const int rows = static_cast<int>(jacobian_.rows());
  if (rows > 0) {
    const double one = 1.0;
    f.dtrsm("R", "L", "T", "N", &rows, &m, &one, w_gg_chol_.data(), &m, jacobian_.data(), &rows, 1, 1, 1, 1);
    f.dtrsm("R", "L", "N", "N", &rows, &m, &one, w_gg_chol_.data(), &m, jacobian_.data(), &rows, 1, 1, 1, 1);
  }
  valid_ = true;
  return StepStatus::kOk;
}

StepStatus Compliance::solve_grasp_compliance(const Eigen::Ref<const Eigen::VectorXd>& b,
                                              Eigen::Ref<Eigen::VectorXd> x) const noexcept {
  if (!valid_) return StepStatus::kFactorizationFailed;
  if (b.size() != w_gg_.rows() || x.size() != w_gg_.rows()) return StepStatus::kInvalidArgument;
  x = b;
  const int m = static_cast<int>(w_gg_.rows());
  const int one_col = 1;
  const int ldx = static_cast<int>(x.size());
  int info = 0;
  detail::blas().dpotrs("L", &m, &one_col, w_gg_chol_.data(), &m, x.data(), &ldx, &info, 1);
  return info == 0 ? StepStatus::kOk : StepStatus::kSolveFailed;
}

StepStatus Compliance::apply_force_increment(const Model& model, Workspace& ws,
                                             const Eigen::Ref<const Eigen::VectorXd>& delta_lambda) noexcept {
  if (&model != model_ || &ws.model() != model_) return StepStatus::kWrongModel;
  if (delta_lambda.size() != delta_lambda_.size()) return StepStatus::kInvalidArgument;
  if (!valid_) return StepStatus::kFactorizationFailed;
  delta_lambda_ = delta_lambda;
  return apply_current_increment(model, ws);
}

StepStatus Compliance::apply_grasp_displacement(
    const Model& model, Workspace& ws, const Eigen::Ref<const Eigen::VectorXd>& delta_grasp) noexcept {
  if (&model != model_ || &ws.model() != model_) return StepStatus::kWrongModel;
  if (delta_grasp.size() != delta_lambda_.size()) return StepStatus::kInvalidArgument;
  const StepStatus s = solve_grasp_compliance(delta_grasp, delta_lambda_);
  if (s != StepStatus::kOk) return s;
  return apply_current_increment(model, ws);
}

// x ← x + K⁻¹ H_gᵀ Δλ with the Δλ in delta_lambda_.
StepStatus Compliance::apply_current_increment(const Model& model, Workspace& ws) noexcept {
  if (options_.full_response) {
    delta_x_.noalias() = response_t_.topRows(delta_lambda_.size()).transpose() * delta_lambda_;
  } else {
    update_rhs_t_.setZero();
    for (const RhsEntry& e : rhs_entries_) update_rhs_t_(0, e.dof) += e.weight * delta_lambda_[e.row];
    if (!ws.solver().solve_transposed(update_rhs_t_.data(), static_cast<int>(update_rhs_t_.rows()),
                                      update_plan_)) {
      return StepStatus::kSolveFailed;
    }
    delta_x_ = update_rhs_t_.row(0).transpose();
  }
  scatter_add_free(model, delta_x_, 1.0, ws.positions());
  return StepStatus::kOk;
}

void Compliance::feature_positions(const Workspace& ws, Eigen::Ref<Eigen::VectorXd> out) const noexcept {
  point_positions(features_, ws.positions(), out);
}

void Compliance::grasp_positions(const Workspace& ws, Eigen::Ref<Eigen::VectorXd> out) const noexcept {
  point_positions(grasps_, ws.positions(), out);
}

StepStatus control_step(const Model& model, Workspace& ws, Compliance& compliance) noexcept {
  StepStatus s = assemble(model, ws, true);
  if (s != StepStatus::kOk) return s;
  s = factorize(model, ws);
  if (s != StepStatus::kOk) return s;
  return compliance.compute(model, ws);
}

}  // namespace softgrasp::fem
