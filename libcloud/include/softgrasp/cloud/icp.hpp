#pragma once
// Rigid point-to-plane ICP (Chen & Medioni 1992; the linearised form of
// Low 2004): find T minimising Σ_i w_i (n_iᵀ (T p_i − q_i))², p_i the source
// (cloud) points, q_i their closest target points and n_i the target normal
// there, alternating correspondences and one Gauss–Newton step on the
// small-rotation linearisation. In the IOS pipeline it aligns the camera's
// cloud with the FE model (paper §4.2.2) before deformable registration.
//
// Two targets:
//  - icp_to_surface: the FE mesh surface. q_i is the exact closest point on
//    the triangles (AABB tree) and n_i that triangle's normal, so noise-free
//    samples of the surface have zero residual at the true pose (no
//    vertex-sampling bias);
//  - icp_to_points: another cloud, normals given or estimated by PCA over the
//    k nearest neighbours (kd_tree.hpp).
//
// Robustness: correspondences farther than max_correspondence_distance are
// dropped, then the worst trim_fraction of the rest (trimmed ICP, Chetverikov
// 2002: a partial view or a deformed region must not drag the pose), then
// residuals beyond huber_delta are down-weighted (Huber). Each linear solve
// is damped (Levenberg) only if the 6×6 normal matrix is singular (a
// sliding-symmetric target such as a plane), which does not move the fixed
// point.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <string>
#include <string_view>
#include <vector>

#include "softgrasp/fem/surface.hpp"

namespace softgrasp::cloud {

struct IcpOptions {
  /// Initial guess of the source → target transform (e.g. camera extrinsics).
  Eigen::Isometry3d initial = Eigen::Isometry3d::Identity();
  int max_iterations = 50;
  /// Converged when one update moves no source point by more than this (m).
  double tolerance = 1e-8;
  /// Correspondences farther than this are ignored (m); 0: no limit.
  double max_correspondence_distance = 0.0;
  /// Fraction of the remaining correspondences with the largest distances
  /// ignored per iteration, in [0, 0.9].
  double trim_fraction = 0.0;
  /// Huber threshold on the point-to-plane residual (m); 0: plain least squares.
  double huber_delta = 0.0;
  /// Neighbours for PCA normals (icp_to_points without normals), ≥ 3.
  int normal_neighbours = 10;
  /// Fewer usable correspondences than this stops with kTooFewCorrespondences.
  int min_correspondences = 6;
};

enum class IcpStop {
  kConverged,
  kMaxIterations,
  kTooFewCorrespondences,
};

[[nodiscard]] std::string_view to_string(IcpStop stop);

struct IcpResult {
  /// Source → target transform (apply to the cloud to bring it onto the target).
  Eigen::Isometry3d transform = Eigen::Isometry3d::Identity();
  IcpStop stop = IcpStop::kMaxIterations;
  [[nodiscard]] bool converged() const { return stop == IcpStop::kConverged; }
  /// Gauss–Newton updates performed.
  int iterations = 0;
  /// Over the correspondences used at the final transform (m): RMS of the
  /// point-to-plane residual n·(Tp − q) and of the distance ‖Tp − q‖.
  double rms_point_to_plane = 0.0;
  double rms_point_to_point = 0.0;
  /// Correspondences used / source points, at the final transform.
  double inlier_fraction = 0.0;
  /// Largest motion of a source point in the last update (m).
  double last_update = 0.0;
  /// rms_point_to_point at the start of each iteration (m).
  std::vector<double> rms_history;
  std::string message;
};

/// Aligns `source` (3 × n, m) with the surface at nodal positions `x`.
[[nodiscard]] IcpResult icp_to_surface(const Eigen::Matrix3Xd& source, const fem::SurfaceMesh& surface,
                                       const Eigen::Matrix3Xd& x, const IcpOptions& options = {});

/// Aligns `source` with the point set `target` (m); `target_normals` (3 ×
/// target.cols(), any sign) or, if empty, PCA normals over
/// options.normal_neighbours neighbours.
[[nodiscard]] IcpResult icp_to_points(const Eigen::Matrix3Xd& source, const Eigen::Matrix3Xd& target,
                                      const IcpOptions& options = {},
                                      const Eigen::Matrix3Xd& target_normals = Eigen::Matrix3Xd());

}  // namespace softgrasp::cloud
