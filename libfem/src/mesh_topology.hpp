#pragma once
// Private: face/edge topology of a tetrahedral mesh shared by validate_mesh()
// and extract_surface(), and the wording of mesh error locations.

#include <array>
#include <string>
#include <vector>

#include "softgrasp/core/error.hpp"
#include "softgrasp/fem/mesh.hpp"
#include "softgrasp/fem/mesh_checks.hpp"

namespace softgrasp::fem::detail {

/// Names nodes and tetrahedra in error messages, with their file and line
/// when known.
class MeshLocator {
 public:
  explicit MeshLocator(const TetMesh& mesh, const MeshSourceMap* where = nullptr);

  /// "liver.msh:1234: element 77" (or "liver.msh: element 77").
  [[nodiscard]] std::string tet_at(Index tet) const;
  /// "element 77 (line 1234)" (or "element 77"), for a second mention.
  [[nodiscard]] std::string tet_ref(Index tet) const;
  /// "liver.msh:56: node 12" / "node 12 (line 56)".
  [[nodiscard]] std::string node_at(Index node) const;
  [[nodiscard]] std::string node_ref(Index node) const;
  /// "node 12", without a line.
  [[nodiscard]] std::string node_name(Index node) const;
  /// The file the tetrahedra came from, or "(in-memory mesh)".
  [[nodiscard]] const std::string& tet_file() const { return tet_file_; }
  [[nodiscard]] const std::string& node_file() const { return node_file_; }

 private:
  [[nodiscard]] std::int64_t tet_line(Index tet) const;
  [[nodiscard]] std::int64_t node_line(Index node) const;
  [[nodiscard]] Tag tet_tag(Index tet) const;
  [[nodiscard]] Tag node_tag(Index node) const;

  const TetMesh& mesh_;
  const MeshSourceMap* where_;
  std::string tet_file_;
  std::string node_file_;
};

/// The boundary triangles of a mesh, oriented outward for positively
/// oriented tetrahedra, sorted by their sorted node triple.
struct BoundaryTriangles {
  std::vector<std::array<Index, 3>> triangles;
  /// The tetrahedron each triangle is a face of.
  std::vector<Index> owners;
};

/// Computes the boundary and checks it: every face in at most two
/// tetrahedra, on opposite sides; every boundary edge in exactly two
/// boundary triangles with opposite directions; one fan of triangles around
/// every boundary node (and node indices in range). Throws core::InputError.
[[nodiscard]] BoundaryTriangles boundary_triangles(const TetMesh& mesh, const MeshLocator& locate);

}  // namespace softgrasp::fem::detail
