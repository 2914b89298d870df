#pragma once
// What a mesh that a reader returned must satisfy (validate_mesh's
// promises), for the mesh harnesses: finite nodes, tetrahedra on valid
// distinct nodes with positive volume, a surface that extract_surface takes.

#include <string>

#include "../fuzz_support.hpp"
#include "softgrasp/fem/mesh.hpp"
#include "softgrasp/fem/mesh_io.hpp"
#include "softgrasp/fem/surface.hpp"

namespace softgrasp::fuzz {

inline void check_mesh(const fem::TetMesh& mesh, std::string_view source) {
  if (!mesh.nodes.allFinite()) finding("a mesh with a non-finite node passed", source);
  if (mesh.node_tags.size() != static_cast<std::size_t>(mesh.num_nodes()) ||
      mesh.tet_tags.size() != mesh.tets.size() || mesh.tets.empty()) {
    finding("a mesh with inconsistent sizes passed", source);
  }
  for (fem::Index t = 0; t < mesh.num_tets(); ++t) {
    for (const fem::Index v : mesh.tets[static_cast<std::size_t>(t)]) {
      if (v < 0 || v >= mesh.num_nodes()) finding("a tetrahedron with a node out of range passed", source);
    }
    if (!(fem::tet_signed_volume(mesh, t) > 0.0))
      finding("a tetrahedron without positive volume passed", source);
  }
  for (const auto& [name, members] : mesh.node_groups) {
    for (const fem::Index v : members) {
      if (v < 0 || v >= mesh.num_nodes()) finding("a node group with a node out of range passed", name);
    }
  }
  parses([&] { (void)fem::extract_surface(mesh); }, source);
}

/// The Gmsh harnesses: the input is a file after its $MeshFormat section,
/// which this supplies for `version` ("2.2", "4.1"), so that every input
/// exercises that version's paths.
inline void fuzz_gmsh(const std::uint8_t* data, std::size_t size, std::string_view version,
                      const std::string& source) {
  const std::string text =
      "$MeshFormat\n" + std::string(version) + " 0 8\n$EndMeshFormat\n" + std::string(as_text(data, size));
  fem::TetMesh mesh;
  if (parses([&] { mesh = fem::parse_gmsh(text, source); }, source)) check_mesh(mesh, source);
}

}  // namespace softgrasp::fuzz
