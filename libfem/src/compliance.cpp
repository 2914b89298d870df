#include "libfem/compliance.hpp"

#include <cmath>
#include <string>

#include <fmt/format.h>

#include "dense_blas.hpp"
#include "libfem/errors.hpp"

namespace softgrasp::fem {
namespace {

void check_points(const Model& model, const std::vector<ConstraintPoint>& points, const char* what, bool must_be_free) {
  const TetMesh& mesh = model.mesh();
  const std::string source = mesh.source.empty() ? std::string("mesh") : mesh.source;
  for (std::size_t p = 0; p < points.size(); ++p) {
    bool any = false;
    for (std::size_t k = 0; k < 3; ++k) {
      const Index node = points[p].nodes[k];
      const double w = points[p].weights[k];
      if (node < 0) continue;
      if (node >= model.num_nodes()) {
        throw InputError(fmt::format("{}: {} point {} refers to node index {} (the mesh has {} nodes)", source, what,
                                     p, node, model.num_nodes()));
      }
      if (!std::isfinite(w)) {
        throw InputError(fmt::format("{}: {} point {} has a non-finite weight", source, what, p));
      }
      if (w == 0.0) continue;
      any = true;
      if (must_be_free && model.is_constrained(node)) {
        const Tag tag = static_cast<std::size_t>(node) < mesh.node_tags.size() ? mesh.node_tags[static_cast<std::size_t>(node)]
                                                                                : static_cast<Tag>(node + 1);
        throw InputError(fmt::format(
            "{}: {} point {} lies on node {} (tag {}), which is fixed or has a prescribed displacement; a grasp "
            "point must be free to move",
            source, what, p, node, tag));
      }
    }
    if (!any) throw InputError(fmt::format("{}: {} point {} has no node with a non-zero weight", source, what, p));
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
                       std::vector<ConstraintPoint> grasps)
    : model_(&model), features_(std::move(features)), grasps_(std::move(grasps)) {
  if (&ws.model() != &model) throw InputError("Compliance: the workspace belongs to another model");
  if (grasps_.empty()) throw InputError("Compliance: at least one grasp point is needed");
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
  if (!detail::blas().complete()) throw InputError("Compliance: BLAS/LAPACK not found in the process");
  ws.solver().prepare_solve(static_cast<int>(ng));
}

StepStatus Compliance::compute(const Model& model, Workspace& ws) noexcept {
  valid_ = false;
  if (&model != model_ || &ws.model() != model_) return StepStatus::kWrongModel;
  if (!ws.solver().is_factorized()) return StepStatus::kFactorizationFailed;
  // Bᵀ = H_g (padded rows stay zero), solved in place into Xᵀ.
  response_t_.setZero();
  for (const RhsEntry& e : rhs_entries_) response_t_(e.row, e.dof) += e.weight;
  if (!ws.solver().solve_transposed(response_t_.data(), static_cast<int>(response_t_.rows()))) {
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
  delta_x_.noalias() = response_t_.topRows(delta_lambda_.size()).transpose() * delta_lambda_;
  scatter_add_free(model, delta_x_, 1.0, ws.positions());
  return StepStatus::kOk;
}

StepStatus Compliance::apply_grasp_displacement(const Model& model, Workspace& ws,
                                                const Eigen::Ref<const Eigen::VectorXd>& delta_grasp) noexcept {
  if (&model != model_ || &ws.model() != model_) return StepStatus::kWrongModel;
  if (delta_grasp.size() != delta_lambda_.size()) return StepStatus::kInvalidArgument;
  const StepStatus s = solve_grasp_compliance(delta_grasp, delta_lambda_);
  if (s != StepStatus::kOk) return s;
  delta_x_.noalias() = response_t_.topRows(delta_lambda_.size()).transpose() * delta_lambda_;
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
