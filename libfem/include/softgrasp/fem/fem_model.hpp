#pragma once
// The immutable half of the FEM (Model/Workspace, as Pinocchio's
// Model/Data): mesh, material, per-tetrahedron rest data, the DOF map with
// the constrained (Dirichlet) nodes eliminated, a fill-reducing node
// ordering, and the CSC sparsity pattern of the reduced stiffness K with a
// per-element scatter map. Built once at setup (allocates, may throw
// core::InputError); never changed afterwards. A Workspace (fem_workspace.hpp)
// holds everything that changes per step and refers to its Model, which must
// outlive it.
//
// DOF numbering. Only free nodes carry DOFs; a constrained node (fixed, or
// with a prescribed displacement) is eliminated: its position is data, its
// coupling to free nodes enters the residual, its reaction is f_int there.
// Free nodes are numbered in a fill-reducing order (AMD or METIS on the
// node graph, followed by an elimination-tree postorder), and node k of that
// order owns DOFs 3k, 3k+1, 3k+2 (x, y, z). K is stored with that numbering
// as its lower triangle (CSC, rows sorted, 3×3 blocks contiguous), which is
// exactly the permuted matrix CHOLMOD's numeric factorisation takes, so no
// permutation or transposition happens per step.

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "softgrasp/core/error.hpp"
#include "softgrasp/fem/element_kernels.hpp"
#include "softgrasp/fem/material.hpp"
#include "softgrasp/fem/mesh.hpp"

namespace softgrasp::fem {

/// Fill-reducing ordering of the free nodes.
enum class Ordering {
  /// All of the below; keep the one with the fewest factorisation flops.
  kAuto,
  /// Approximate minimum degree (cholmod_amd).
  kAmd,
  /// METIS_NodeND (cholmod_metis).
  kMetis,
  /// CHOLMOD's nested dissection: METIS node bisection recursively, then
  /// constrained minimum degree (cholmod_nested_dissection).
  kNestedDissection,
};

struct ModelOptions {
  Ordering ordering = Ordering::kAuto;
};

/// Where the 3×3 block (row node `row`, column node `col`; local indices
/// 0..3 of the tetrahedron) of an element matrix goes in the CSC values of
/// K: entry (3·row + i, 3·col + d) is added to values[pos[d] + i], for i ≥ d
/// on a diagonal block (row == col, lower triangle only) and all i otherwise.
struct BlockScatter {
  std::array<std::int32_t, 3> pos{};
  std::uint8_t row = 0;
  std::uint8_t col = 0;
};

/// Figures of the symbolic factorisation predicted at setup.
struct FactorPrediction {
  Ordering ordering = Ordering::kAmd;
  /// Flops of one numeric factorisation (CHOLMOD's Common->fl).
  double flops = 0.0;
  /// Non-zeros of the factor L (CHOLMOD's Common->lnz).
  double nnz_l = 0.0;
};

class Model {
 public:
  /// Builds the model. `constrained_nodes` are internal node indices whose
  /// positions are prescribed (fixed at rest or moved by a prescribed
  /// displacement); duplicates are allowed. Throws core::InputError for invalid
  /// material parameters, a node index out of range, no free node, or a
  /// tetrahedron with non-positive rest volume (naming its tag).
  Model(TetMesh mesh, const MaterialParams& material, std::span<const Index> constrained_nodes,
        const ModelOptions& options = {});
  /// Pinned in memory: Workspaces, Compliances and the solver refer to its
  /// arrays. Hold it by value where it is built, or in a unique_ptr.
  Model(const Model&) = delete;
  Model& operator=(const Model&) = delete;
  Model(Model&&) = delete;
  Model& operator=(Model&&) = delete;

  [[nodiscard]] const TetMesh& mesh() const { return mesh_; }
  [[nodiscard]] const MaterialParams& material() const { return material_; }
  [[nodiscard]] const LameParameters& lame() const { return lame_; }
  [[nodiscard]] const NeoHookeanConstants& neo_hookean() const { return neo_hookean_; }
  [[nodiscard]] Index num_nodes() const { return mesh_.num_nodes(); }
  [[nodiscard]] Index num_tets() const { return mesh_.num_tets(); }
  [[nodiscard]] Index num_free_nodes() const { return static_cast<Index>(free_nodes_.size()); }
  /// Number of unknowns, 3 × num_free_nodes().
  [[nodiscard]] int num_dofs() const { return 3 * num_free_nodes(); }

  /// First DOF of `node` (its x; y and z follow), or −1 if constrained.
  [[nodiscard]] int dof(Index node) const { return node_dof_[static_cast<std::size_t>(node)]; }
  [[nodiscard]] bool is_constrained(Index node) const { return dof(node) < 0; }
  /// Constrained nodes, sorted ascending, unique.
  [[nodiscard]] const std::vector<Index>& constrained_nodes() const { return constrained_nodes_; }
  /// Free nodes in DOF order: free_nodes()[k] owns DOFs 3k..3k+2.
  [[nodiscard]] const std::vector<Index>& free_nodes() const { return free_nodes_; }

  [[nodiscard]] const TetRestData& rest(Index tet) const { return rest_[static_cast<std::size_t>(tet)]; }
  [[nodiscard]] const std::vector<TetRestData>& rest() const { return rest_; }

  /// CSC pattern of the lower triangle of K (num_dofs() square).
  [[nodiscard]] const std::vector<int>& col_ptr() const { return col_ptr_; }
  [[nodiscard]] const std::vector<int>& row_idx() const { return row_idx_; }
  [[nodiscard]] int nnz() const { return static_cast<int>(row_idx_.size()); }
  /// The blocks of tetrahedron `tet` that land in K (those between free nodes).
  [[nodiscard]] std::span<const BlockScatter> scatter(Index tet) const {
    const auto t = static_cast<std::size_t>(tet);
    return {scatter_.data() + scatter_offset_[t], scatter_.data() + scatter_offset_[t + 1]};
  }

  [[nodiscard]] const FactorPrediction& prediction() const { return prediction_; }
  /// Mean rest edge length (m), a length scale for tolerances.
  [[nodiscard]] double edge_length() const { return edge_length_; }
  /// E · edge_length()² (N): the force of a unit strain on one element face.
  [[nodiscard]] double force_scale() const { return material_.young_modulus * edge_length_ * edge_length_; }

 private:
  TetMesh mesh_;
  MaterialParams material_;
  LameParameters lame_;
  NeoHookeanConstants neo_hookean_;
  std::vector<Index> constrained_nodes_;
  std::vector<Index> free_nodes_;
  std::vector<int> node_dof_;
  std::vector<TetRestData> rest_;
  std::vector<int> col_ptr_;
  std::vector<int> row_idx_;
  std::vector<BlockScatter> scatter_;
  std::vector<std::size_t> scatter_offset_;
  FactorPrediction prediction_;
  double edge_length_ = 0.0;
};

}  // namespace softgrasp::fem
