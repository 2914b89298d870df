#pragma once
// Chamfer distance, as the paper uses it (§6, IOS experiments: "computes
// the average distance of each point in one point cloud to the closest point
// in the other"), over both directions and NOT squared:
//
//   d_C(A, B) = ½ · ( mean_{a∈A} min_{b∈B} ‖a − b‖  +  mean_{b∈B} min_{a∈A} ‖b − a‖ )   (m)
//
// i.e. the mean of the two one-sided mean nearest-neighbour distances. So it
// reads as "the typical gap" in metres, comparable with the paper's
// terminal figures (1.18–3.62 mm). Other common variants: the sum of the two
// means (= 2 d_C), squared distances (a different unit), or one mean over
// the pooled |A| + |B| points (differs when |A| ≠ |B|); ChamferResult keeps
// both one-sided means so any of the first two can be formed.
//
// Against a mesh surface (registration diagnostics) the surface side is the
// surface itself for cloud → mesh (exact point-to-triangle distance, so a
// perfect fit gives 0 and not half an edge length) and the surface nodes for
// mesh → cloud.
//
// Every query goes through a k-d tree (or the surface AABB tree): O((|A| +
// |B|) log) and never O(|A|·|B|).

#include <Eigen/Core>
#include <span>

#include "softgrasp/cloud/kd_tree.hpp"
#include "softgrasp/cloud/surface_locator.hpp"
#include "softgrasp/core/error.hpp"
#include "softgrasp/fem/surface.hpp"

namespace softgrasp::cloud {

struct ChamferResult {
  /// mean_{a∈A} d(a, B) (m).
  double a_to_b = 0.0;
  /// mean_{b∈B} d(b, A) (m).
  double b_to_a = 0.0;
  /// (a_to_b + b_to_a) / 2 (m): the Chamfer distance.
  double distance = 0.0;
  /// max_{a∈A} d(a, B) and max_{b∈B} d(b, A) (m): the one-sided Hausdorff
  /// distances, for spotting a few far outliers a mean hides.
  double max_a_to_b = 0.0;
  double max_b_to_a = 0.0;
};

/// d_C between two point sets (3 × n, m). Throws core::InputError if either is empty.
[[nodiscard]] ChamferResult chamfer_distance(const Eigen::Matrix3Xd& a, const Eigen::Matrix3Xd& b);
/// The same with trees already built.
[[nodiscard]] ChamferResult chamfer_distance(const KdTree& a, const KdTree& b);

/// A = a cloud, B = a mesh surface at positions `x`: cloud → surface by
/// exact closest point, surface nodes → cloud by nearest cloud point.
/// Throws core::InputError if the cloud or `surface_nodes` is empty.
[[nodiscard]] ChamferResult chamfer_to_surface(const KdTree& cloud, const SurfaceLocator& surface,
                                               std::span<const fem::Index> surface_nodes,
                                               const Eigen::Matrix3Xd& x);
/// Convenience: builds the trees.
[[nodiscard]] ChamferResult chamfer_to_surface(const Eigen::Matrix3Xd& cloud, const fem::SurfaceMesh& surface,
                                               const Eigen::Matrix3Xd& x);

}  // namespace softgrasp::cloud
