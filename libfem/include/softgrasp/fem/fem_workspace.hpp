#pragma once
// The mutable half of the FEM: everything that changes per step for one
// Model (positions, internal forces, stiffness values, element rotations,
// the CHOLMOD factorisation). Built once from a Model, which must outlive
// it; after construction nothing here allocates. Non-copyable (it owns
// CHOLMOD handles), movable.

#include <Eigen/Core>
#include <span>
#include <vector>

#include "softgrasp/core/error.hpp"
#include "softgrasp/fem/cholmod_solver.hpp"
#include "softgrasp/fem/fem_model.hpp"

namespace softgrasp::fem {

class Workspace {
 public:
  /// Positions at rest; assembles and factorises the rest stiffness (also to
  /// warm CHOLMOD up). Throws core::InputError if that stiffness is not positive
  /// definite, i.e. the constrained nodes do not remove every rigid-body
  /// motion.
  explicit Workspace(const Model& model, const CholmodOptions& options = {});
  Workspace(Workspace&&) noexcept = default;
  Workspace& operator=(Workspace&&) noexcept = default;
  Workspace(const Workspace&) = delete;
  Workspace& operator=(const Workspace&) = delete;

  [[nodiscard]] const Model& model() const { return *model_; }

  /// Current nodal positions x (m), 3 × num_nodes. Columns of constrained
  /// nodes are their prescribed positions; change them to move the
  /// boundary. Call assemble() (fem_step.hpp) after changing any column.
  [[nodiscard]] Eigen::Matrix3Xd& positions() { return positions_; }
  [[nodiscard]] const Eigen::Matrix3Xd& positions() const { return positions_; }
  /// positions − rest positions (m); allocates (not for the loop thread).
  [[nodiscard]] Eigen::Matrix3Xd displacements() const { return positions_ - model_->mesh().nodes; }
  /// Resets positions to rest (does not reassemble).
  void reset_positions() { positions_ = model_->mesh().nodes; }

  /// Internal nodal forces f_int(x) (N) of the last assemble(), 3 ×
  /// num_nodes; at constrained nodes this is the reaction the support must
  /// supply (minus any external load there).
  [[nodiscard]] const Eigen::Matrix3Xd& internal_forces() const { return internal_forces_; }
  [[nodiscard]] Eigen::Matrix3Xd& internal_forces() { return internal_forces_; }

  /// Values of the lower triangle of K(x) (N/m) aligned with
  /// model().row_idx(), from the last assemble() with stiffness.
  [[nodiscard]] std::span<const double> stiffness_values() const { return stiffness_values_; }
  [[nodiscard]] std::span<double> stiffness_values() { return stiffness_values_; }

  /// Per-tetrahedron rotation of the corotational law (identity for the
  /// other laws), from the last assemble() with stiffness.
  [[nodiscard]] const std::vector<Eigen::Matrix3d>& rotations() const { return rotations_; }
  [[nodiscard]] std::vector<Eigen::Matrix3d>& rotations() { return rotations_; }

  /// Strain energy Σ_e V_e W_e at the last assemble() (J).
  [[nodiscard]] double strain_energy() const { return strain_energy_; }
  void set_strain_energy(double e) { strain_energy_ = e; }

  /// Tetrahedra with det F ≤ 0 at the last assemble().
  [[nodiscard]] int num_inverted() const { return num_inverted_; }
  void set_num_inverted(int n) { num_inverted_ = n; }

  [[nodiscard]] CholmodSolver& solver() { return solver_; }
  [[nodiscard]] const CholmodSolver& solver() const { return solver_; }

  /// Scratch vector of num_dofs() entries for callers' reduced vectors.
  [[nodiscard]] Eigen::VectorXd& dof_scratch() { return dof_scratch_; }

 private:
  const Model* model_;
  Eigen::Matrix3Xd positions_;
  Eigen::Matrix3Xd internal_forces_;
  std::vector<double> stiffness_values_;
  std::vector<Eigen::Matrix3d> rotations_;
  int num_inverted_ = 0;
  double strain_energy_ = 0.0;
  CholmodSolver solver_;
  Eigen::VectorXd dof_scratch_;
};

}  // namespace softgrasp::fem
