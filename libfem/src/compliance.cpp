#include "libfem/compliance.hpp"

#include <cmath>
#include <string>

#include <fmt/format.h>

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

// rows 3p..3p+2 of out = H_p applied to the DOF-order columns of X.
void gather_rows(const Model& model, const std::vector<ConstraintPoint>& points, const Eigen::MatrixXd& X,
                 Eigen::MatrixXd& out) {
  out.setZero();
  for (std::size_t p = 0; p < points.size(); ++p) {
    for (std::size_t k = 0; k < 3; ++k) {
      const Index node = points[p].nodes[k];
      if (node < 0 || points[p].weights[k] == 0.0) continue;
      const int dof = model.dof(node);
      if (dof < 0) continue;  // constrained: δ does not move with the DOFs
      out.middleRows<3>(static_cast<Eigen::Index>(3 * p)) += points[p].weights[k] * X.middleRows<3>(dof);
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
  rhs_ = Eigen::MatrixXd::Zero(n, ng);
  for (std::size_t p = 0; p < grasps_.size(); ++p) {
    for (std::size_t k = 0; k < 3; ++k) {
      const Index node = grasps_[p].nodes[k];
      if (node < 0 || grasps_[p].weights[k] == 0.0) continue;
      const int dof = model.dof(node);
      for (int d = 0; d < 3; ++d) rhs_(dof + d, static_cast<Eigen::Index>(3 * p) + d) += grasps_[p].weights[k];
    }
  }
  response_ = Eigen::MatrixXd::Zero(n, ng);
  w_fg_ = Eigen::MatrixXd::Zero(nf, ng);
  w_gg_ = Eigen::MatrixXd::Zero(ng, ng);
  w_gg_inv_ = Eigen::MatrixXd::Zero(ng, ng);
  jacobian_ = Eigen::MatrixXd::Zero(nf, ng);
  llt_ = Eigen::LLT<Eigen::MatrixXd>(static_cast<Eigen::Index>(ng));
  llt_.compute(Eigen::MatrixXd::Identity(ng, ng));
  delta_lambda_ = Eigen::VectorXd::Zero(ng);
  delta_x_ = Eigen::VectorXd::Zero(n);
  ws.solver().prepare_solve(static_cast<int>(ng));
}

StepStatus Compliance::compute(const Model& model, Workspace& ws) noexcept {
  if (&model != model_ || &ws.model() != model_) return StepStatus::kWrongModel;
  if (!ws.solver().is_factorized()) return StepStatus::kFactorizationFailed;
  if (!ws.solver().solve(rhs_.data(), response_.data(), static_cast<int>(rhs_.cols()))) {
    return StepStatus::kSolveFailed;
  }
  gather_rows(model, grasps_, response_, w_gg_);
  gather_rows(model, features_, response_, w_fg_);
  llt_.compute(w_gg_);
  if (llt_.info() != Eigen::Success) return StepStatus::kComplianceNotPositiveDefinite;
  w_gg_inv_.setIdentity();
  llt_.solveInPlace(w_gg_inv_);
  // J = W_fg W_gg⁻¹, in row blocks so that Eigen's GEMM blocking buffers stay
  // small enough for the stack whatever the number of features.
  constexpr Eigen::Index kRows = 48;
  for (Eigen::Index r = 0; r < jacobian_.rows(); r += kRows) {
    const Eigen::Index m = std::min(kRows, jacobian_.rows() - r);
    jacobian_.middleRows(r, m).noalias() = w_fg_.middleRows(r, m) * w_gg_inv_;
  }
  return StepStatus::kOk;
}

StepStatus Compliance::apply_force_increment(const Model& model, Workspace& ws,
                                             const Eigen::Ref<const Eigen::VectorXd>& delta_lambda) noexcept {
  if (&model != model_ || &ws.model() != model_) return StepStatus::kWrongModel;
  if (delta_lambda.size() != delta_lambda_.size()) return StepStatus::kInvalidArgument;
  delta_lambda_ = delta_lambda;
  delta_x_.noalias() = response_ * delta_lambda_;
  scatter_add_free(model, delta_x_, 1.0, ws.positions());
  return StepStatus::kOk;
}

StepStatus Compliance::apply_grasp_displacement(const Model& model, Workspace& ws,
                                                const Eigen::Ref<const Eigen::VectorXd>& delta_grasp) noexcept {
  if (&model != model_ || &ws.model() != model_) return StepStatus::kWrongModel;
  if (delta_grasp.size() != delta_lambda_.size()) return StepStatus::kInvalidArgument;
  delta_lambda_.noalias() = w_gg_inv_ * delta_grasp;
  delta_x_.noalias() = response_ * delta_lambda_;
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
