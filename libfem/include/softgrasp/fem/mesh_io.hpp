#pragma once
// Reading and writing tetrahedral meshes.
//
// Readers accept Gmsh MSH 2.2 and 4.1 ASCII (4-node tetrahedra, element type
// 4; lower-dimensional elements only contribute physical-group membership)
// and TetGen .node/.ele pairs. Every reader validates what it reads
// (validate_mesh, mesh.hpp / mesh_checks.hpp) and throws core::InputError naming the
// file, the line or element and the problem, e.g.
//   liver.msh:1234: element 77 references node tag 9999, which is not in $Nodes
// No malformed input crashes or yields a partial mesh.
//
// Gmsh specifics:
//  - binary MSH, MSH 4.0/3, partitioned files, and element types other than
//    4 (tetrahedron), 15 (point), 1 (line), 2 (triangle) are rejected
//    (e.g. 10-node tetrahedra: "unsupported element type 11 (only 4-node
//    tetrahedra, type 4) ...").
//  - Sections other than $MeshFormat, $PhysicalNames, $Entities, $Nodes and
//    $Elements ($NodeData, $Periodic, $Comments, ...) are skipped.
//  - Physical groups become TetMesh::node_groups by name (unnamed: by number).
//  - Nodes outside every tetrahedron: gmsh 4.8 writes, when no physical group
//    is defined, a node (and point element) for every geometry point, also
//    ones no tetrahedron uses (an arc's centre). A node used only by
//    point/line/triangle elements of no physical group is therefore dropped;
//    one in a physical group but in no tetrahedron is an error, and so is a
//    node no element uses (an unreferenced node).
// TetGen specifics: indices may start at 0 or 1 (they are the tags); a file
// whose tetrahedra are all negatively oriented (TetGen's convention) is
// reordered to positive; non-zero point boundary markers M give groups
// "boundary_marker_M", an integral first tetrahedron attribute R gives
// "region_R".

#include <cstddef>
#include <filesystem>
#include <span>
#include <string_view>

#include "softgrasp/core/error.hpp"
#include "softgrasp/fem/mesh.hpp"

namespace softgrasp::fem {

/// The largest mesh file (each TetGen file) a reader accepts: 256 MiB, about
/// 7·10^5 nodes with their tetrahedra in Gmsh 4.1 text, already far more than
/// the FE model can factorise per control step. A larger file (or a device
/// that never ends, such as /dev/zero) is refused before it is read.
inline constexpr std::size_t kMaxMeshFileBytes = std::size_t{256} << 20;

/// Reads a mesh by extension: `.msh` (Gmsh 2.2/4.1 ASCII), `.node` or `.ele`
/// (TetGen; the sibling file with the same stem is read too). Throws core::InputError.
[[nodiscard]] TetMesh read_mesh(const std::filesystem::path& path);

[[nodiscard]] TetMesh read_gmsh(const std::filesystem::path& path);
[[nodiscard]] TetMesh read_tetgen(const std::filesystem::path& node_or_ele_path);

/// The readers' parsers, on file contents: `text` (binary-safe) is named
/// `source` in messages; for TetGen, the .node and the .ele file's contents.
[[nodiscard]] TetMesh parse_gmsh(std::string_view text, const std::string& source);
[[nodiscard]] TetMesh parse_tetgen(std::string_view node_text, const std::string& node_source,
                                   std::string_view ele_text, const std::string& ele_source);

/// Writes a VTU (ParaView XML UnstructuredGrid, ASCII, cell type 10) of the
/// mesh at rest positions, with point data `node_tag` (Int64) and, when
/// given, `displacement` (Float64 × 3, num_nodes, m), and cell data
/// `element_tag` (Int64) and, when given, `von_mises` (Float64, num_tets, Pa).
/// Doubles are written in their shortest round-trip form. The file is written
/// to a temporary sibling and renamed into place, so `path` is either the old
/// file or the complete new one. Throws core::InputError naming `path` if it cannot
/// be written. Sizes that do not match the mesh are a caller bug (abort).
void write_vtu(const std::filesystem::path& path, const TetMesh& mesh,
               const Eigen::Matrix3Xd* displacement = nullptr, std::span<const double> von_mises = {});

}  // namespace softgrasp::fem
