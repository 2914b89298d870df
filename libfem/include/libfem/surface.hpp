#pragma once
// The boundary surface of a tetrahedral mesh: the faces that belong to
// exactly one tetrahedron, oriented outward.

#include <Eigen/Core>

#include <array>
#include <span>
#include <vector>

#include "libfem/mesh.hpp"

namespace softgrasp::fem {

struct SurfaceMesh {
  /// Boundary triangles as internal node indices, counter-clockwise seen
  /// from outside (normal = (b − a) × (c − a) points out of the body).
  std::vector<std::array<Index, 3>> triangles;
  /// Unit outward normal of each triangle (rest configuration).
  Eigen::Matrix3Xd triangle_normals;
  /// Area-weighted unit outward normal of each surface node, aligned with
  /// `nodes`.
  Eigen::Matrix3Xd node_normals;
  /// Internal indices of the nodes on the surface, sorted ascending.
  std::vector<Index> nodes;
};

/// Extracts the boundary surface. Throws MeshError (naming mesh.source and
/// the edge's node tags) if the surface is not a closed 2-manifold.
[[nodiscard]] SurfaceMesh extract_surface(const TetMesh& mesh);

/// A point on a surface triangle, in barycentric coordinates (sum to 1).
struct SurfacePoint {
  Index triangle = -1;
  std::array<Index, 3> nodes{};
  Eigen::Vector3d barycentric = Eigen::Vector3d::Zero();
};

/// The point of the surface (positions `x`, 3 × num_nodes) closest to `p`.
[[nodiscard]] SurfacePoint closest_surface_point(const SurfaceMesh& surface, const Eigen::Matrix3Xd& x,
                                                 const Eigen::Vector3d& p);

/// The surface node (internal index) closest to `p` at positions `x`.
[[nodiscard]] Index closest_surface_node(const SurfaceMesh& surface, const Eigen::Matrix3Xd& x,
                                         const Eigen::Vector3d& p);

/// `count` points chosen from `pool` (internal node indices) by farthest-point
/// sampling on positions `x`, starting from the pool point farthest from the
/// pool's centroid. Deterministic. Requires 0 < count <= pool.size().
[[nodiscard]] std::vector<Index> farthest_point_sampling(const Eigen::Matrix3Xd& x, std::span<const Index> pool,
                                                         int count);

}  // namespace softgrasp::fem
