#pragma once
// A static 3-D k-d tree over a point set (nanoflann underneath; the heavy
// nanoflann header stays in kd_tree.cpp behind a pimpl). Built once
// (O(n log n)), then nearest, k-nearest and radius queries in O(log n)
// expected. Queries are const and may run concurrently.
//
// Ties between equidistant points are broken arbitrarily (nanoflann's
// traversal order); callers needing a deterministic rule compare distances.

#include <Eigen/Core>
#include <cstddef>
#include <limits>
#include <memory>
#include <span>
#include <vector>

namespace softgrasp::cloud {

class KdTree {
 public:
  struct Neighbor {
    /// Column of the point in points(), or −1 if there is none.
    Eigen::Index index = -1;
    /// Squared Euclidean distance to the query (m²).
    double squared_distance = std::numeric_limits<double>::infinity();
  };

  /// Builds the tree over the columns of `points` (m), which it keeps (a
  /// copy, or moved in). An empty set is allowed: every query then finds
  /// nothing.
  explicit KdTree(Eigen::Matrix3Xd points);
  ~KdTree();
  KdTree(KdTree&&) noexcept;
  KdTree& operator=(KdTree&&) noexcept;
  KdTree(const KdTree&) = delete;
  KdTree& operator=(const KdTree&) = delete;

  [[nodiscard]] Eigen::Index size() const;
  [[nodiscard]] const Eigen::Matrix3Xd& points() const;

  /// The nearest point (index −1 if the tree is empty).
  [[nodiscard]] Neighbor nearest(const Eigen::Vector3d& query) const;

  /// The min(out.size(), size()) nearest points, closest first, written to
  /// the front of `out`; returns how many. Allocation-free.
  std::size_t nearest_k(const Eigen::Vector3d& query, std::span<Neighbor> out) const;

  /// Every point within `radius` (m, inclusive), closest first, into `out`
  /// (cleared first).
  void within_radius(const Eigen::Vector3d& query, double radius, std::vector<Neighbor>& out) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Local planes by PCA over the `k` nearest points of each point (itself
/// included): the neighbourhood centroid (a denoised position on the
/// surface) and the unit normal, the eigenvector of the smallest eigenvalue
/// of the neighbourhood covariance (unoriented). Requires k ≥ 3 and at least
/// 3 points; both 3 × size().
struct LocalPlanes {
  Eigen::Matrix3Xd centroids;
  Eigen::Matrix3Xd normals;
};
[[nodiscard]] LocalPlanes fit_local_planes(const KdTree& tree, int k);

/// Unit normals by PCA: for each point, the eigenvector of the smallest
/// eigenvalue of the covariance of its `k` nearest points (itself included).
/// Unoriented (the sign is arbitrary; point-to-plane ICP does not need it).
/// Requires k ≥ 3 and at least 3 points in the tree; returns 3 × size().
[[nodiscard]] Eigen::Matrix3Xd estimate_normals(const KdTree& tree, int k);

}  // namespace softgrasp::cloud
