#pragma once
// Helpers for the mesh, surface, VTU and quality tests (header-only).

#include <gtest/gtest.h>
#include <unistd.h>

#include <array>
#include <atomic>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <string_view>
#include <utility>

#include "softgrasp/fem/mesh.hpp"
#include "softgrasp/test_support/test_files.hpp"

namespace softgrasp::fem::testing {

/// A fixture file shipped in libfem/test/data/.
inline std::filesystem::path data_path(std::string_view name) {
  return std::filesystem::path(SOFTGRASP_SOURCE_DIR) / "libfem" / "test" / "data" / name;
}

using test_support::TempDir;

inline std::string read_file(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

/// A unit cube [0, n·h]^3 of n^3 cells, each split into the 6 Kuhn
/// tetrahedra around its main diagonal (independent of the library's own
/// generator, so the tests do not depend on it). Not validated.
inline TetMesh kuhn_cube(int n, double h = 1.0) {
  TetMesh mesh;
  const int m = n + 1;
  mesh.nodes.resize(3, m * m * m);
  const auto id = [m](int i, int j, int k) { return static_cast<Index>(i + m * (j + m * k)); };
  for (int k = 0; k < m; ++k) {
    for (int j = 0; j < m; ++j) {
      for (int i = 0; i < m; ++i) mesh.nodes.col(id(i, j, k)) = Eigen::Vector3d(i * h, j * h, k * h);
    }
  }
  // The 6 monotone paths from corner 000 to 111 (one per axis permutation).
  constexpr std::array<std::array<int, 3>, 6> kPaths{
      {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}}};
  for (int k = 0; k < n; ++k) {
    for (int j = 0; j < n; ++j) {
      for (int i = 0; i < n; ++i) {
        for (const auto& path : kPaths) {
          std::array<int, 3> c{i, j, k};
          std::array<Index, 4> tet{};
          tet[0] = id(c[0], c[1], c[2]);
          for (std::size_t s = 0; s < 3; ++s) {
            ++c[static_cast<std::size_t>(path[s])];
            tet[s + 1] = id(c[0], c[1], c[2]);
          }
          // Make it positive (odd permutations give negative volume).
          if (tet_signed_volume(mesh.nodes.col(tet[0]), mesh.nodes.col(tet[1]), mesh.nodes.col(tet[2]),
                                mesh.nodes.col(tet[3])) < 0) {
            std::swap(tet[1], tet[2]);
          }
          mesh.tets.push_back(tet);
        }
      }
    }
  }
  return mesh;
}

/// A regular tetrahedron of edge `a`, positively oriented. Not validated.
inline TetMesh regular_tet(double a = 1.0) {
  TetMesh mesh;
  mesh.nodes.resize(3, 4);
  mesh.nodes.col(0) = Eigen::Vector3d(1, 1, 1);
  mesh.nodes.col(1) = Eigen::Vector3d(1, -1, -1);
  mesh.nodes.col(2) = Eigen::Vector3d(-1, 1, -1);
  mesh.nodes.col(3) = Eigen::Vector3d(-1, -1, 1);
  mesh.nodes *= a / (2.0 * std::sqrt(2.0));  // edge of the above is 2·√2
  mesh.tets = {{0, 1, 2, 3}};
  if (tet_signed_volume(mesh, 0) < 0) std::swap(mesh.tets[0][1], mesh.tets[0][2]);
  return mesh;
}

// Two tetrahedra sharing the face (2, 3, 4); a triangle and a point carry
// physical groups; MSH 4.1 with parametric nodes, comments, an unnamed
// group and a $NodeData section to skip.
inline constexpr const char* kTwoTetsMsh41 = R"($MeshFormat
4.1 0 8
$EndMeshFormat
$Comments
a comment that mentions $Nodes
$EndComments
$PhysicalNames
2
2 5 "bottom face"
3 6 "tissue"
$EndPhysicalNames
$Entities
1 0 1 1
1 0 0 0 1 7
1 0 0 0 1 1 0 1 5 0
1 0 0 0 1 1 1 1 6 0
$EndEntities
$Nodes
3 5 1 5
0 1 0 1
1
0 0 0
2 1 1 3
2
3
4
1 0 0 0.1 0.2
0 1 0 0.3 0.4
0 0 1 0.5 0.6
3 1 0 1
5
1 1 1
$EndNodes
$Elements
3 4 10 21
0 1 15 1
10 1
2 1 2 1
11 1 2 3
3 1 4 2
20 1 2 3 4
21 2 3 4 5
$EndElements
$NodeData
1
"displacement"
1
0.0
3
0
3
5
1 0 0 0
2 0 0 0
3 0 0 0
4 0 0 0
5 0 0 0
$EndNodeData
)";

inline constexpr const char* kTwoTetsMsh22 = R"($MeshFormat
2.2 0 8
$EndMeshFormat
$PhysicalNames
2
2 5 "bottom face"
3 6 "tissue"
$EndPhysicalNames
$Nodes
5
1 0 0 0
2 1 0 0
3 0 1 0
4 0 0 1
5 1 1 1
$EndNodes
$Elements
4
10 15 2 7 1 1
11 2 2 5 1 1 2 3
20 4 2 6 1 1 2 3 4
21 4 2 6 1 2 3 4 5
$EndElements
)";

}  // namespace softgrasp::fem::testing
