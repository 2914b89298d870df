#pragma once
// Per-element stress for output (VTU cell data, CLI summaries).

#include <Eigen/Core>
#include <span>
#include <vector>

#include "softgrasp/core/error.hpp"
#include "softgrasp/fem/fem_model.hpp"
#include "softgrasp/fem/fem_workspace.hpp"
#include "softgrasp/fem/material.hpp"
#include "softgrasp/fem/mesh.hpp"

namespace softgrasp::fem {

/// von Mises stress (Pa) of every tetrahedron at positions rest +
/// `displacement` (m, 3 × num_nodes), from the Cauchy stress of the law in
/// `material` (element_kernels.hpp: cauchy_stress). NaN for an inverted
/// Neo-Hookean element. Throws core::InputError if the sizes do not match.
[[nodiscard]] std::vector<double> von_mises_stress(const TetMesh& mesh, const MaterialParams& material,
                                                   const Eigen::Matrix3Xd& displacement);

/// The same at the workspace's current positions, into `out` (num_tets
/// entries; allocation-free). Returns false if `out` has the wrong size.
bool von_mises_stress(const Model& model, const Workspace& ws, std::span<double> out) noexcept;

}  // namespace softgrasp::fem
