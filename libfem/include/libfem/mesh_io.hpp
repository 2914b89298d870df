#pragma once
// Reading and writing tetrahedral meshes.
//
// Readers accept Gmsh MSH 2.2 and 4.1 ASCII (4-node tetrahedra, element type
// 4; lower-dimensional elements only contribute physical-group membership)
// and TetGen .node/.ele pairs. Every reader validates what it reads (see
// mesh_checks.hpp) and throws MeshError naming the file, the line or element
// and the problem; no malformed input crashes or yields a partial mesh.

#include <filesystem>
#include <span>

#include "libfem/mesh.hpp"

namespace softgrasp::fem {

/// Reads a mesh by extension: `.msh` (Gmsh 2.2/4.1 ASCII), `.node` or `.ele`
/// (TetGen; the sibling file with the same stem is read too). Throws MeshError.
[[nodiscard]] TetMesh read_mesh(const std::filesystem::path& path);

[[nodiscard]] TetMesh read_gmsh(const std::filesystem::path& path);
[[nodiscard]] TetMesh read_tetgen(const std::filesystem::path& node_or_ele_path);

/// Writes a VTU (ParaView XML UnstructuredGrid, ASCII) of the mesh at rest
/// positions, with point data `node_tag` and, when given, `displacement`
/// (3 × num_nodes, m) and cell data `von_mises` (num_tets, Pa).
void write_vtu(const std::filesystem::path& path, const TetMesh& mesh,
               const Eigen::Matrix3Xd* displacement = nullptr,
               std::span<const double> von_mises = {});

}  // namespace softgrasp::fem
