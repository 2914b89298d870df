#pragma once
// A linear (4-node) tetrahedral mesh as loaded from a file. Nodes and
// tetrahedra are stored densely (internal indices 0..n-1); the file's own
// tags are kept beside them because user-facing ids are always the file's
// node tags (ARCHITECTURE.md, Conventions).
//
// Every reader (mesh_io.hpp) returns a mesh that has passed validate_mesh().
// Code that builds a TetMesh itself (a box-mesh generator, a test) fills
// `nodes`, `tets` and optionally the tags and groups, then calls
// validate_mesh() once; that orients the tetrahedra, runs every load-time
// check (listed at validate_mesh below) and builds the tag lookup behind
// node_index():
//
//   TetMesh mesh;
//   mesh.nodes = ...;                 // 3 x n, m
//   mesh.tets = {{0, 1, 2, 3}, ...};  // any consistent orientation
//   mesh.source = "box generator";    // named in error messages
//   validate_mesh(mesh);              // throws core::InputError; tags default to 1..n

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "softgrasp/core/error.hpp"

namespace softgrasp::fem {

/// Dense internal index of a node or element (0-based).
using Index = std::int32_t;
/// A tag as written in the mesh file (user-facing id).
using Tag = std::int64_t;

struct TetMesh {
  /// Rest positions, one column per node (m).
  Eigen::Matrix3Xd nodes;
  /// File tag of each node; node_tags[i] is the tag of column i of `nodes`.
  std::vector<Tag> node_tags;
  /// Tetrahedra as four internal node indices, positively oriented
  /// (det[x1-x0, x2-x0, x3-x0] > 0).
  std::vector<std::array<Index, 4>> tets;
  /// File tag of each tetrahedron.
  std::vector<Tag> tet_tags;
  /// Physical groups by name (Gmsh) -> internal indices of every node that
  /// belongs to an element of that group (points, lines, triangles or tets),
  /// sorted and unique. A Gmsh physical group without a name in
  /// $PhysicalNames is keyed by its number in decimal ("7"); groups of
  /// different dimensions with the same name are merged. TetGen files give
  /// "boundary_marker_M" (nodes with a non-zero boundary marker M in .node)
  /// and "region_R" (nodes of tetrahedra whose first .ele attribute is the
  /// integer R). Groups without nodes are not listed.
  std::map<std::string, std::vector<Index>> node_groups;
  /// Path of the file this mesh was read from (for error messages). For
  /// TetGen, the .ele file.
  std::string source;
  /// Internal node indices ordered by ascending node tag; built by
  /// validate_mesh() (and so by every reader) for node_index(). Rebuild with
  /// build_node_lookup() after changing node_tags.
  std::vector<Index> nodes_by_tag;

  [[nodiscard]] Index num_nodes() const { return static_cast<Index>(nodes.cols()); }
  [[nodiscard]] Index num_tets() const { return static_cast<Index>(tets.size()); }
  /// Internal index of the node with file tag `tag`, if any. O(log n) with
  /// the lookup `nodes_by_tag` (built by validate_mesh / build_node_lookup);
  /// while it has not been built (its size differs from node_tags') this
  /// falls back to a linear scan. After editing node_tags, rebuild it.
  [[nodiscard]] std::optional<Index> node_index(Tag tag) const;
  /// Internal index of the tetrahedron with file tag `tag`, if any. O(n).
  [[nodiscard]] std::optional<Index> tet_index(Tag tag) const;
};

/// What validate_mesh() accepts.
struct MeshValidationOptions {
  /// A tetrahedron is degenerate when |volume| < degenerate_volume_tolerance
  /// × (bounding-box diagonal)³.
  double degenerate_volume_tolerance = 1e-12;
  /// If every tetrahedron has det[x1-x0, x2-x0, x3-x0] < 0, that is the
  /// source's convention (TetGen's, for one) and all are reordered (nodes 1
  /// and 2 swapped) to positive. If false, any negative tetrahedron is an
  /// error. Mixed signs are always an error (inverted tetrahedra).
  bool accept_uniform_negative_orientation = true;
};

/// Validates and finalises a mesh built in memory; every reader calls it.
/// In order:
///  - fills empty `node_tags` with 1..num_nodes and empty `tet_tags` with
///    1..num_tets (any other size mismatch is an error);
///  - checks: at least one tetrahedron, finite coordinates, unique node and
///    tetrahedron tags, node indices in range and distinct within each
///    tetrahedron, every node used by a tetrahedron, no two tetrahedra on the
///    same four nodes, no degenerate tetrahedra, a consistent orientation
///    (see MeshValidationOptions), no two nodes at the same position (within
///    1e-9 of the bounding-box diagonal: the two sides of a crack), every face shared by at most two
///    tetrahedra lying on opposite sides of it, and a boundary surface that
///    is a 2-manifold (every boundary edge in exactly two boundary triangles,
///    the triangles around every boundary node forming one fan);
///  - reorders negatively oriented tetrahedra (see above) so all are positive;
///  - sorts and de-duplicates every node group (indices must be in range);
///  - builds `nodes_by_tag`.
/// Throws core::InputError naming `source`, the node or element tag and the problem;
/// on error the mesh may have been partly modified (tags filled, groups
/// sorted) and must not be used.
void validate_mesh(TetMesh& mesh, const MeshValidationOptions& options = {});

/// (Re)builds `nodes_by_tag` from `node_tags`. Does not check uniqueness
/// (validate_mesh does).
void build_node_lookup(TetMesh& mesh);

/// Signed volume of tetrahedron `tet` at rest positions (m^3):
/// det[x1-x0, x2-x0, x3-x0] / 6, positive for a validated mesh.
[[nodiscard]] double tet_signed_volume(const TetMesh& mesh, Index tet);

/// The same for four explicit points.
[[nodiscard]] double tet_signed_volume(const Eigen::Vector3d& x0, const Eigen::Vector3d& x1,
                                       const Eigen::Vector3d& x2, const Eigen::Vector3d& x3);

}  // namespace softgrasp::fem
