// The scene loader (fem::parse_scene) on YAML text, as the file
// <tmp>/scene.yaml: its mesh is read relative to that, from a scratch tree
// holding a small generated box.msh (27 nodes, physical groups xmin..zmax)
// and links to the shipped meshes (liver.msh, tissue.msh, beam.msh,
// liver_coarse.msh, beam_coarse.msh). Seeds: the shipped scenes and
// tests/fuzz/seeds/scene/ (every selection form on box.msh).

#include <fmt/format.h>

#include "../fuzz_support.hpp"
#include "softgrasp/fem/mesh_generators.hpp"
#include "softgrasp/fem/scene.hpp"
#include "temp_tree.hpp"

namespace {

using namespace softgrasp;

/// `mesh` as Gmsh 2.2 text: its node groups as physical groups of point elements.
std::string gmsh22(const fem::TetMesh& mesh) {
  std::string names;
  std::string points;
  int phys = 0;
  std::size_t elements = 0;
  for (const auto& [name, members] : mesh.node_groups) {
    ++phys;
    names += fmt::format("0 {} \"{}\"\n", phys, name);
    for (const fem::Index v : members) {
      points += fmt::format("{} 15 2 {} {} {}\n", ++elements, phys, phys,
                            mesh.node_tags[static_cast<std::size_t>(v)]);
    }
  }
  std::string out = fmt::format(
      "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n$PhysicalNames\n{}\n{}$EndPhysicalNames\n", phys, names);
  out += fmt::format("$Nodes\n{}\n", mesh.num_nodes());
  for (fem::Index i = 0; i < mesh.num_nodes(); ++i) {
    out += fmt::format("{} {} {} {}\n", mesh.node_tags[static_cast<std::size_t>(i)], mesh.nodes(0, i),
                       mesh.nodes(1, i), mesh.nodes(2, i));
  }
  out += fmt::format("$EndNodes\n$Elements\n{}\n{}", elements + mesh.tets.size(), points);
  for (const auto& t : mesh.tets) {
    out += fmt::format("{} 4 2 0 0 {} {} {} {}\n", ++elements, mesh.node_tags[static_cast<std::size_t>(t[0])],
                       mesh.node_tags[static_cast<std::size_t>(t[1])],
                       mesh.node_tags[static_cast<std::size_t>(t[2])],
                       mesh.node_tags[static_cast<std::size_t>(t[3])]);
  }
  return out + "$EndElements\n";
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  fuzz::write_temp("box.msh", gmsh22(fem::make_box_mesh(2, 2, 2, 0.1, 0.1, 0.05)));
  for (const char* m : {"liver.msh", "tissue.msh", "beam.msh", "liver_coarse.msh", "beam_coarse.msh"}) {
    fuzz::link_shipped(m, std::string("config/scenes/") + m);
  }
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::filesystem::path path = fuzz::temp_tree() / "scene.yaml";
  fem::Scene scene;
  if (fuzz::parses([&] { scene = fem::parse_scene(fuzz::as_text(data, size), path); }, path.string())) {
    // What the loader promises (scene.hpp).
    if (scene.feature_nodes.size() <= scene.candidate_nodes.size())
      fuzz::finding("n_f <= n_g passed", "scene");
    if (scene.fixed_nodes.size() < 3) fuzz::finding("fewer than 3 fixed nodes passed", "scene");
    if (!fem::kPlausibleYoungModulus.contains(scene.material.young_modulus)) {
      fuzz::finding("an implausible Young's modulus passed", "scene");
    }
  }
  return 0;
}
