#include "softgrasp/loop/compliance_snapshot.hpp"

#include <utility>

namespace softgrasp::loop {

ComplianceEngine::ComplianceEngine(const fem::Model& model, std::vector<fem::ConstraintPoint> features,
                                   std::vector<fem::ConstraintPoint> grasps)
    : model_(&model),
      workspace_(model),
      compliance_(model, workspace_, std::move(features), std::move(grasps)) {
  const Eigen::Index ng = 3 * compliance_.num_grasps();
  unit_ = Eigen::VectorXd::Zero(ng);
  column_ = Eigen::VectorXd::Zero(ng);
}

void ComplianceEngine::size(ComplianceSnapshot& s) const {
  const Eigen::Index ng = 3 * compliance_.num_grasps();
  const Eigen::Index nf = 3 * compliance_.num_features();
  s.w_fg = Eigen::MatrixXd::Zero(nf, ng);
  s.w_gg = Eigen::MatrixXd::Zero(ng, ng);
  s.w_gg_inverse = Eigen::MatrixXd::Zero(ng, ng);
  s.jacobian = Eigen::MatrixXd::Zero(nf, ng);
  s.response_t = Eigen::MatrixXd::Zero(ng, model_->num_dofs());
  s.valid = false;
}

void ComplianceEngine::size(ModelConfiguration& c) const {
  c.positions = model_->mesh().nodes;
  c.time_ns = 0;
  c.tick = 0;
}

fem::StepStatus ComplianceEngine::compute(const ModelConfiguration& config,
                                          ComplianceSnapshot& out) noexcept {
  out.valid = false;
  if (config.positions.cols() != workspace_.positions().cols()) return fem::StepStatus::kInvalidArgument;
  workspace_.positions() = config.positions;  // same size: no allocation
  const fem::StepStatus status = fem::control_step(*model_, workspace_, compliance_);
  if (status != fem::StepStatus::kOk) return status;
  out.w_fg = compliance_.w_fg();
  out.w_gg = compliance_.w_gg();
  out.jacobian = compliance_.jacobian();
  out.response_t = compliance_.grasp_response_transposed().topRows(out.response_t.rows());
  for (Eigen::Index i = 0; i < unit_.size(); ++i) {
    unit_.setZero();
    unit_[i] = 1.0;
    const fem::StepStatus s = compliance_.solve_grasp_compliance(unit_, column_);
    if (s != fem::StepStatus::kOk) return s;
    out.w_gg_inverse.col(i) = column_;
  }
  out.config_time_ns = config.time_ns;
  out.config_tick = config.tick;
  out.serial = ++serial_;
  out.valid = true;
  return fem::StepStatus::kOk;
}

}  // namespace softgrasp::loop
