#include "softgrasp/fem/fem_workspace.hpp"

#include <fmt/format.h>

#include "softgrasp/core/error.hpp"
#include "softgrasp/fem/fem_step.hpp"

namespace softgrasp::fem {

Workspace::Workspace(const Model& model, const CholmodOptions& options)
    : model_(&model),
      positions_(model.mesh().nodes),
      internal_forces_(Eigen::Matrix3Xd::Zero(3, model.num_nodes())),
      stiffness_values_(static_cast<std::size_t>(model.nnz()), 0.0),
      rotations_(static_cast<std::size_t>(model.num_tets()), Eigen::Matrix3d::Identity()),
      solver_(model.num_dofs(), model.col_ptr(), model.row_idx(), options),
      dof_scratch_(Eigen::VectorXd::Zero(model.num_dofs())) {
  const StepStatus assembled = assemble(model, *this, true);
  SOFTGRASP_INVARIANT(assembled == StepStatus::kOk);  // rest elements are valid (Model checked them)
  // Three factorisations: the first two are CHOLMOD's warm-up (numeric
  // factor, arena sizing), the third runs the steady-state path once.
  for (int i = 0; i < 3; ++i) {
    const StepStatus s = factorize(model, *this);
    if (s != StepStatus::kOk) {
      throw core::InputError(fmt::format(
          "{}: the stiffness at rest is not positive definite ({}, at DOF {} of {}): the constrained nodes "
          "({}) do not remove every rigid-body motion",
          model.mesh().source.empty() ? std::string("mesh") : model.mesh().source, to_string(s),
          solver_.failed_column(), model.num_dofs(), model.constrained_nodes().size()));
    }
  }
  solver_.prepare_solve(1);
}

}  // namespace softgrasp::fem
