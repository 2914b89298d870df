#pragma once
// Deformable registration of the FE model onto a point cloud of the target
// shape (paper §4.2.2, after Petit et al. 2017, "Tracking elastic deformable
// objects with an RGB-D sensor"): virtual springs between the mesh surface
// and the cloud, in both directions, deform the FE model quasi-statically
// until the fit to the cloud stops improving. The FE model's elasticity is
// the regulariser: the registered shape is an equilibrium of the tissue
// under the spring forces, so the motion of surface points along the
// surface (which the shape alone does not determine) is the one the
// material prefers.
//
// Formulation. Y = {y_j} the cloud (aligned, m), x the nodal positions, S the
// free surface nodes, A the rest surface area, L the diagonal of the rest
// bounding box, E Young's modulus. Spring energy (per unit area, so it does
// not depend on the mesh or cloud resolution):
//   E_s(x) = ½ k [ w_m Σ_{i∈S} a_i (n_jᵀ (y_j − x_i))²  +  w_c Σ_j (A/|Y|) ‖y_j − π(y_j; x)‖² ],
//   k = spring_stiffness · E / L  (Pa/m),
// a_i the rest area of node i (⅓ of its triangles'); mesh → cloud: y_j =
// NN_Y(x_i) the nearest cloud point and n_j the cloud's PCA normal there
// (plane_neighbours points), so a node is pulled onto the cloud's surface,
// not onto one discrete sample (point-to-point springs drag the mesh
// tangentially towards the samples and cannot get below half the cloud
// spacing); cloud → mesh: π(y; x) the exact closest point of the surface at
// x (barycentric on a triangle; its force is spread over the triangle's
// nodes by the barycentric weights). Each iteration freezes the
// correspondences at x_k and takes one Newton step on
//   f_int(x) = f_hold + f_s(x),   f_hold = f_int(x_current)
// (the load that holds the current state, zero at rest), i.e.
//   (K(x_k) + D_s) Δx = f_hold + f_s(x_k) − f_int(x_k),
// D_s the spring stiffness as 3×3 blocks on the node diagonal (for the
// cloud → mesh springs the row-sum lumping of the barycentric coupling,
// which is ≥ the exact one, so the step never overshoots); Δx is scaled
// down so no node moves more than max_step. Correspondences are then
// recomputed (a non-rigid ICP).
//
// Stop: the fit (the Chamfer distance with point-to-plane distances on the
// mesh side, see RegistrationResult::fit_history) has not improved by more
// than relative_tolerance over `patience` iterations, or max_iterations.
// The best iterate (lowest fit) is returned; the Chamfer distance (paper's
// definition, chamfer.hpp, cloud ↔ surface) is reported before and after.
//
// Partial views: a cloud of only part of the organ must not pull the unseen
// surface onto the seen part; set mesh_to_cloud_weight = 0 (or a
// max_correspondence_distance) then — cloud → mesh springs alone only act
// where there is data.

#include <Eigen/Core>
#include <string>
#include <string_view>
#include <vector>

#include "softgrasp/cloud/chamfer.hpp"
#include "softgrasp/core/error.hpp"
#include "softgrasp/fem/fem_model.hpp"
#include "softgrasp/fem/surface.hpp"

namespace softgrasp::planner {

struct RegistrationOptions {
  /// Spring stiffness per unit area in units of E / L (dimensionless; see
  /// the header comment). Larger fits tighter but follows noise more: on the
  /// liver, 30–100 is best for noise-free clouds, 10 for 1 mm noise
  /// (docs/targets.md has the figures).
  double spring_stiffness = 10.0;
  /// w_m: weight of the mesh → cloud springs (each free surface node to its
  /// nearest cloud point), ≥ 0.
  double mesh_to_cloud_weight = 0.5;
  /// w_c: weight of the cloud → mesh springs (each cloud point to its
  /// closest surface point), ≥ 0. w_m + w_c > 0.
  double cloud_to_mesh_weight = 0.5;
  /// Cloud points per local plane (PCA) of the mesh → cloud springs, ≥ 3.
  int plane_neighbours = 10;
  /// Pairs farther apart than this are ignored (m); 0: no limit.
  double max_correspondence_distance = 0.0;
  int max_iterations = 60;
  /// Stop when the best fit has improved by less than this fraction over
  /// the last `patience` iterations.
  double relative_tolerance = 1e-3;
  int patience = 4;
  /// Largest nodal motion per iteration (m); 0: half the mean edge length.
  double max_step = 0.0;
};

enum class RegistrationStop {
  kConverged,
  kMaxIterations,
  /// Assembly or factorisation failed (e.g. K + D_s not positive definite
  /// after elements inverted); the best iterate so far is returned.
  kSolverFailed,
};

[[nodiscard]] std::string_view to_string(RegistrationStop stop);

struct RegistrationResult {
  /// Registered nodal positions, 3 × num_nodes (m): the best iterate.
  Eigen::Matrix3Xd positions;
  /// Cloud ↔ surface Chamfer at the current positions and at `positions`.
  cloud::ChamferResult chamfer_before;
  cloud::ChamferResult chamfer_after;
  /// Chamfer distance (m) at each evaluated iterate, starting with the current positions.
  std::vector<double> chamfer_history;
  /// The fit measure that drives convergence, per iterate (m): ½ (mean
  /// cloud → surface distance + mean distance of the surface nodes to the
  /// cloud's local planes). It is the Chamfer distance without its floor: the
  /// nearest-point distance from a node to a discrete cloud is ≈ half the
  /// cloud's spacing even for a perfect fit.
  std::vector<double> fit_history;
  /// Newton steps taken.
  int iterations = 0;
  /// Index into chamfer_history of the returned iterate.
  int best_iteration = 0;
  RegistrationStop stop = RegistrationStop::kMaxIterations;
  [[nodiscard]] bool converged() const { return stop == RegistrationStop::kConverged; }
  /// Elements with det F ≤ 0 at the returned iterate.
  int num_inverted = 0;
  /// The spring stiffness used, k (Pa/m).
  double stiffness = 0.0;
  std::string message;
};

/// Registers the model (its mesh, material and constrained nodes; rest
/// positions in model.mesh()) onto `cloud` (3 × n, m, already in the mesh
/// frame), starting from nodal positions `current` (3 × num_nodes; the
/// constrained nodes' columns are kept as given). `surface` must be the
/// boundary of model.mesh() (as fem::Scene::surface). Throws core::InputError for
/// an empty cloud, non-finite input, wrong sizes or invalid options.
[[nodiscard]] RegistrationResult register_deformable(const fem::Model& model, const fem::SurfaceMesh& surface,
                                                     const Eigen::Matrix3Xd& current,
                                                     const Eigen::Matrix3Xd& cloud,
                                                     const RegistrationOptions& options = {});

}  // namespace softgrasp::planner
