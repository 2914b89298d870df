#include "softgrasp/fem/surface.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cstddef>
#include <tuple>
#include <utility>

#include "mesh_topology.hpp"

namespace softgrasp::fem {

SurfaceMesh extract_surface(const TetMesh& mesh) {
  const detail::MeshLocator locate(mesh);
  detail::BoundaryTriangles boundary = detail::boundary_triangles(mesh, locate);

  SurfaceMesh surface;
  surface.triangles = std::move(boundary.triangles);
  const auto num_triangles = static_cast<Eigen::Index>(surface.triangles.size());
  surface.triangle_normals.resize(3, num_triangles);
  surface.triangle_areas.resize(num_triangles);

  for (const auto& tri : surface.triangles) {
    for (Index v : tri) surface.nodes.push_back(v);
  }
  std::sort(surface.nodes.begin(), surface.nodes.end());
  surface.nodes.erase(std::unique(surface.nodes.begin(), surface.nodes.end()), surface.nodes.end());
  surface.node_normals = Eigen::Matrix3Xd::Zero(3, static_cast<Eigen::Index>(surface.nodes.size()));

  for (Eigen::Index t = 0; t < num_triangles; ++t) {
    const auto& tri = surface.triangles[static_cast<std::size_t>(t)];
    const Eigen::Vector3d a = mesh.nodes.col(tri[0]);
    const Eigen::Vector3d area_vector = 0.5 * (mesh.nodes.col(tri[1]) - a).cross(mesh.nodes.col(tri[2]) - a);
    const double area = area_vector.norm();
    surface.triangle_areas(t) = area;
    surface.triangle_normals.col(t) =
        area > 0.0 ? Eigen::Vector3d(area_vector / area) : Eigen::Vector3d::Zero();
    for (Index v : tri) {
      const auto it = std::lower_bound(surface.nodes.begin(), surface.nodes.end(), v);
      surface.node_normals.col(it - surface.nodes.begin()) += area_vector;
    }
  }
  for (Eigen::Index i = 0; i < surface.node_normals.cols(); ++i) {
    const double norm = surface.node_normals.col(i).norm();
    if (norm > 0.0) surface.node_normals.col(i) /= norm;
  }
  return surface;
}

int surface_euler_characteristic(const SurfaceMesh& surface) {
  std::vector<std::pair<Index, Index>> edges;
  edges.reserve(surface.triangles.size() * 3);
  for (const auto& tri : surface.triangles) {
    for (std::size_t e = 0; e < 3; ++e) {
      const Index a = tri[e];
      const Index b = tri[(e + 1) % 3];
      edges.emplace_back(std::min(a, b), std::max(a, b));
    }
  }
  std::sort(edges.begin(), edges.end());
  const auto num_edges = std::unique(edges.begin(), edges.end()) - edges.begin();
  return static_cast<int>(static_cast<std::ptrdiff_t>(surface.nodes.size()) - num_edges +
                          static_cast<std::ptrdiff_t>(surface.triangles.size()));
}

double surface_area(const SurfaceMesh& surface) { return surface.triangle_areas.sum(); }

}  // namespace softgrasp::fem
