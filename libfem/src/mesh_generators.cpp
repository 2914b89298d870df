#include "softgrasp/fem/mesh_generators.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <string>

#include "softgrasp/core/error.hpp"

namespace softgrasp::fem {

TetMesh make_box_mesh(int nx, int ny, int nz, double lx, double ly, double lz,
                      const Eigen::Vector3d& origin) {
  if (nx < 1 || ny < 1 || nz < 1) {
    throw core::InputError(
        fmt::format("make_box_mesh: cell counts must be >= 1, got {} x {} x {}", nx, ny, nz));
  }
  if (!(lx > 0.0) || !(ly > 0.0) || !(lz > 0.0)) {
    throw core::InputError(fmt::format("make_box_mesh: lengths must be > 0 m, got {} x {} x {}", lx, ly, lz));
  }
  const int px = nx + 1;
  const int py = ny + 1;
  const int pz = nz + 1;
  auto id = [&](int i, int j, int k) { return static_cast<Index>(i + px * (j + py * k)); };

  TetMesh mesh;
  mesh.source = fmt::format("box mesh {}x{}x{} cells, {}x{}x{} m", nx, ny, nz, lx, ly, lz);
  mesh.nodes.resize(3, static_cast<Eigen::Index>(px) * py * pz);
  for (int k = 0; k < pz; ++k) {
    for (int j = 0; j < py; ++j) {
      for (int i = 0; i < px; ++i) {
        mesh.nodes.col(id(i, j, k)) = origin + Eigen::Vector3d(lx * i / nx, ly * j / ny, lz * k / nz);
      }
    }
  }

  // Kuhn subdivision: one tet per permutation of the axes, along the path
  // 000 -> e_p0 -> e_p0 + e_p1 -> 111.
  constexpr std::array<std::array<int, 3>, 6> kPerms = {
      {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}}};
  mesh.tets.reserve(static_cast<std::size_t>(6) * nx * ny * nz);
  for (int k = 0; k < nz; ++k) {
    for (int j = 0; j < ny; ++j) {
      for (int i = 0; i < nx; ++i) {
        for (const auto& perm : kPerms) {
          std::array<int, 3> c = {0, 0, 0};
          std::array<Index, 4> tet{};
          tet[0] = id(i, j, k);
          for (int s = 0; s < 3; ++s) {
            c[static_cast<std::size_t>(perm[static_cast<std::size_t>(s)])] = 1;
            tet[static_cast<std::size_t>(s) + 1] = id(i + c[0], j + c[1], k + c[2]);
          }
          const Eigen::Vector3d x0 = mesh.nodes.col(tet[0]);
          const double det = (mesh.nodes.col(tet[1]) - x0)
                                 .dot((mesh.nodes.col(tet[2]) - x0).cross(mesh.nodes.col(tet[3]) - x0));
          if (det < 0.0) std::swap(tet[1], tet[2]);
          mesh.tets.push_back(tet);
        }
      }
    }
  }

  auto add_face = [&](const std::string& name, int axis, int value) {
    std::vector<Index>& group = mesh.node_groups[name];
    for (int k = 0; k < pz; ++k) {
      for (int j = 0; j < py; ++j) {
        for (int i = 0; i < px; ++i) {
          const int c = axis == 0 ? i : (axis == 1 ? j : k);
          if (c == value) group.push_back(id(i, j, k));
        }
      }
    }
  };
  add_face("xmin", 0, 0);
  add_face("xmax", 0, nx);
  add_face("ymin", 1, 0);
  add_face("ymax", 1, ny);
  add_face("zmin", 2, 0);
  add_face("zmax", 2, nz);

  validate_mesh(mesh);
  return mesh;
}

}  // namespace softgrasp::fem
