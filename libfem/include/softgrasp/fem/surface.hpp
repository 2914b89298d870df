#pragma once
// The boundary surface of a tetrahedral mesh: the faces that belong to
// exactly one tetrahedron, oriented outward.

#include <Eigen/Core>
#include <array>
#include <span>
#include <vector>

#include "softgrasp/core/error.hpp"
#include "softgrasp/fem/mesh.hpp"

namespace softgrasp::fem {

struct SurfaceMesh {
  /// Boundary triangles as internal node indices, counter-clockwise seen
  /// from outside (normal = (b − a) × (c − a) points out of the body).
  std::vector<std::array<Index, 3>> triangles;
  /// Unit outward normal of each triangle (rest configuration).
  Eigen::Matrix3Xd triangle_normals;
  /// Area of each triangle (rest configuration, m^2).
  Eigen::VectorXd triangle_areas;
  /// Area-weighted unit outward normal of each surface node, aligned with
  /// `nodes`.
  Eigen::Matrix3Xd node_normals;
  /// Internal indices of the nodes on the surface, sorted ascending.
  std::vector<Index> nodes;
};

/// Extracts the boundary surface. Triangles come in a deterministic order
/// (by their sorted node indices). Throws core::InputError (naming mesh.source and
/// the node tags of the offending edge or node) if the surface is not a
/// closed 2-manifold; a mesh that passed validate_mesh() never throws.
[[nodiscard]] SurfaceMesh extract_surface(const TetMesh& mesh);

/// V − E + F of the surface: 2 per closed component of genus 0.
[[nodiscard]] int surface_euler_characteristic(const SurfaceMesh& surface);

/// Total area of the surface at rest (m^2).
[[nodiscard]] double surface_area(const SurfaceMesh& surface);

/// A point on a surface triangle, in barycentric coordinates (sum to 1).
struct SurfacePoint {
  Index triangle = -1;
  std::array<Index, 3> nodes{};
  Eigen::Vector3d barycentric = Eigen::Vector3d::Zero();
};

/// Closest point of triangle (a, b, c) to p, as barycentric weights
/// (Ericson, Real-Time Collision Detection, §5.1.5): exact in every Voronoi
/// region of the triangle; a zero-area triangle gives its nearest vertex.
[[nodiscard]] Eigen::Vector3d closest_point_barycentric(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                                        const Eigen::Vector3d& b, const Eigen::Vector3d& c);

/// The point of the surface (positions `x`, 3 × num_nodes) closest to `p`:
/// exact point-triangle distance, brute force over the triangles (O(#tri),
/// allocation-free). Ties go to the lowest triangle index. Requires a
/// non-empty surface and `x` with a column for every surface node.
[[nodiscard]] SurfacePoint closest_surface_point(const SurfaceMesh& surface, const Eigen::Matrix3Xd& x,
                                                 const Eigen::Vector3d& p);

/// The surface node (internal index) closest to `p` at positions `x`; ties go
/// to the lowest index. Same requirements as closest_surface_point.
[[nodiscard]] Index closest_surface_node(const SurfaceMesh& surface, const Eigen::Matrix3Xd& x,
                                         const Eigen::Vector3d& p);

/// `count` points chosen from `pool` (internal node indices) by farthest-point
/// sampling on positions `x`, starting from the pool point farthest from the
/// pool's centroid; each further point maximises the distance to the points
/// already chosen (ties: the earliest in `pool`). Deterministic; returns the
/// points in the order chosen, without repeats if `pool` has none.
/// Requires 0 < count <= pool.size() and pool indices < x.cols() (checked:
/// a violation is a caller bug and aborts; validate user input first).
[[nodiscard]] std::vector<Index> farthest_point_sampling(const Eigen::Matrix3Xd& x,
                                                         std::span<const Index> pool, int count);

}  // namespace softgrasp::fem
