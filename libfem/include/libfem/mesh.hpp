#pragma once
// A linear (4-node) tetrahedral mesh as loaded from a file. Nodes and
// tetrahedra are stored densely (internal indices 0..n-1); the file's own
// tags are kept beside them because user-facing ids are always the file's
// node tags (ARCHITECTURE.md, Conventions).

#include <Eigen/Core>

#include <array>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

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
  /// sorted and unique.
  std::map<std::string, std::vector<Index>> node_groups;
  /// Path of the file this mesh was read from (for error messages).
  std::string source;

  [[nodiscard]] Index num_nodes() const { return static_cast<Index>(nodes.cols()); }
  [[nodiscard]] Index num_tets() const { return static_cast<Index>(tets.size()); }
  /// Internal index of the node with file tag `tag`, if any. O(log n).
  [[nodiscard]] std::optional<Index> node_index(Tag tag) const;
};

}  // namespace softgrasp::fem
