#pragma once
// Per-step operations on a Model/Workspace pair: assembly of f_int and K at
// the current positions, and the numeric refactorisation. Allocation-free,
// never throw; errors are StepStatus values. The control-step kernel that
// adds the compliance and Jacobian is in compliance.hpp.

#include <Eigen/Core>
#include <string_view>

#include "softgrasp/fem/fem_model.hpp"
#include "softgrasp/fem/fem_workspace.hpp"

namespace softgrasp::fem {

enum class StepStatus {
  kOk,
  /// A Neo-Hookean element has det F ≤ 0 (its energy is undefined).
  kInvertedElement,
  /// K is not positive definite (e.g. a buckling or unstable Neo-Hookean state).
  kNotPositiveDefinite,
  /// CHOLMOD failed otherwise, or there is no valid factorisation to use.
  kFactorizationFailed,
  kSolveFailed,
  /// W_gg is not positive definite (grasp points linearly dependent).
  kComplianceNotPositiveDefinite,
  /// The workspace (or compliance) was built for another Model.
  kWrongModel,
  /// An argument has the wrong size.
  kInvalidArgument,
};

[[nodiscard]] std::string_view to_string(StepStatus status);

/// Evaluates the internal forces and the strain energy at ws.positions() and, if `with_stiffness`,
/// refills the stiffness values (and, for the corotational law, the element
/// rotations) through the model's scatter map. Linear and corotational
/// elements with det F ≤ 0 are counted in ws.num_inverted() (the polar
/// decomposition removes the reflection, so they still have a rotation);
/// a Neo-Hookean one stops the assembly with kInvertedElement. `tangent`
/// selects the corotational tangent (SOFA's, the default, or the consistent
/// one); it does not affect the other laws.
[[nodiscard]] StepStatus assemble(const Model& model, Workspace& ws, bool with_stiffness = true,
                                  CorotationalTangent tangent = CorotationalTangent::kSofa) noexcept;

/// Numeric factorisation of the stiffness values last assembled.
[[nodiscard]] StepStatus factorize(const Model& model, Workspace& ws) noexcept;

/// Copies the free-node entries of a 3 × num_nodes field into DOF order.
void gather_free(const Model& model, const Eigen::Matrix3Xd& nodal,
                 Eigen::Ref<Eigen::VectorXd> reduced) noexcept;
/// Adds `scale` × a DOF-order vector to the free-node columns of `nodal`.
void scatter_add_free(const Model& model, const Eigen::Ref<const Eigen::VectorXd>& reduced, double scale,
                      Eigen::Matrix3Xd& nodal) noexcept;

}  // namespace softgrasp::fem
