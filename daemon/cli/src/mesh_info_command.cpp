#include <fmt/core.h>

#include "commands.hpp"
#include "softgrasp/core/error.hpp"
#include "softgrasp/fem/mesh_io.hpp"
#include "softgrasp/fem/mesh_quality.hpp"
#include "softgrasp/fem/surface.hpp"

namespace softgrasp::cli {

int run_mesh_info(const MeshInfoOptions& options) {
  try {
    const fem::TetMesh mesh = fem::read_mesh(options.mesh);
    const fem::SurfaceMesh surface = fem::extract_surface(mesh);
    const fem::MeshQuality q = fem::compute_quality(mesh);
    const Eigen::Vector3d lo = mesh.nodes.rowwise().minCoeff();
    const Eigen::Vector3d hi = mesh.nodes.rowwise().maxCoeff();

    fmt::print("mesh             {}\n", options.mesh.string());
    fmt::print("nodes            {}\n", mesh.num_nodes());
    fmt::print("tetrahedra       {}\n", mesh.num_tets());
    fmt::print("surface          {} triangles, {} nodes\n", surface.triangles.size(), surface.nodes.size());
    fmt::print("volume           {:.6e} m^3\n", q.volume);
    fmt::print("bounding box     [{:.4f}, {:.4f}, {:.4f}] .. [{:.4f}, {:.4f}, {:.4f}] m\n", lo.x(), lo.y(),
               lo.z(), hi.x(), hi.y(), hi.z());
    fmt::print("tet volume       min {:.3e}  max {:.3e} m^3\n", q.min_tet_volume, q.max_tet_volume);
    fmt::print("dihedral angle   min {:.2f}  max {:.2f} deg\n", q.min_dihedral_deg, q.max_dihedral_deg);
    fmt::print("aspect ratio     max {:.3f}  mean {:.3f} (radius ratio, regular tet = 1)\n",
               q.max_aspect_ratio, q.mean_aspect_ratio);
    if (!mesh.node_groups.empty()) {
      fmt::print("physical groups ");
      for (const auto& [name, nodes] : mesh.node_groups) fmt::print(" {} ({} nodes)", name, nodes.size());
      fmt::print("\n");
    }
    return kExitOk;
  } catch (...) {
    return report_exception("mesh-info");
  }
}

}  // namespace softgrasp::cli
