#pragma once
// Exact closest point on a triangulated surface for many queries: an AABB
// tree over the surface triangles at given nodal positions. libfem's
// closest_surface_point() is the brute-force O(#triangles) reference (right
// for a handful of key points); clouds of 10⁴–10⁵ points need this
// O(log #triangles) version. Rebuild (update()) when the positions change:
// it is O(T log T), cheap next to one FEM step.

#include <Eigen/Core>
#include <array>
#include <limits>
#include <vector>

#include "softgrasp/fem/surface.hpp"

namespace softgrasp::cloud {

struct SurfaceHit {
  /// The closest point as a barycentric point on a surface triangle.
  fem::SurfacePoint point;
  /// Its position (m).
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  /// Squared distance from the query (m²).
  double squared_distance = std::numeric_limits<double>::infinity();
};

class SurfaceLocator {
 public:
  /// Builds the tree for `surface` at nodal positions `x` (3 × num_nodes,
  /// m). Keeps a copy of the triangles and of the positions it needs;
  /// `surface` need not outlive it. Requires a non-empty surface.
  SurfaceLocator(const fem::SurfaceMesh& surface, const Eigen::Matrix3Xd& x);

  /// Rebuilds for new positions of the same surface.
  void update(const Eigen::Matrix3Xd& x);

  /// The closest surface point to `p` (ties: the lowest triangle index).
  [[nodiscard]] SurfaceHit closest(const Eigen::Vector3d& p) const;

  /// Unit normal of triangle `t` at the current positions ((b−a)×(c−a),
  /// outward for a libfem surface).
  [[nodiscard]] Eigen::Vector3d triangle_normal(fem::Index t) const;

  [[nodiscard]] std::size_t num_triangles() const { return triangles_.size(); }

 private:
  struct Node {
    Eigen::Vector3d lo;
    Eigen::Vector3d hi;
    // Leaf: triangles order_[first .. first + count); inner: count == 0
    // and two children.
    int first = 0;
    int count = 0;
    int left = -1;
    int right = -1;
  };
  int build(int begin, int end);

  std::vector<std::array<fem::Index, 3>> triangles_;
  Eigen::Matrix3Xd x_;
  std::vector<int> order_;
  std::vector<Eigen::Vector3d> centroids_;
  std::vector<Node> nodes_;
};

/// Closest point of a triangle as barycentric weights (libfem's, re-exported).
using fem::closest_point_barycentric;

}  // namespace softgrasp::cloud
