#include "softgrasp/planner/registration.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "softgrasp/cloud/kd_tree.hpp"
#include "softgrasp/cloud/point_cloud.hpp"
#include "softgrasp/cloud/surface_locator.hpp"
#include "softgrasp/core/error.hpp"
#include "softgrasp/fem/fem_step.hpp"
#include "softgrasp/fem/fem_workspace.hpp"

namespace softgrasp::planner {

namespace {

void check_options(const RegistrationOptions& o) {
  if (!(o.spring_stiffness > 0.0) || !std::isfinite(o.spring_stiffness)) {
    throw core::InputError("RegistrationOptions.spring_stiffness: expected a finite value > 0");
  }
  if (!(o.mesh_to_cloud_weight >= 0.0) || !(o.cloud_to_mesh_weight >= 0.0) ||
      !(o.mesh_to_cloud_weight + o.cloud_to_mesh_weight > 0.0)) {
    throw core::InputError(
        "RegistrationOptions: mesh_to_cloud_weight and cloud_to_mesh_weight must be ≥ 0, not both 0");
  }
  if (!(o.max_correspondence_distance >= 0.0)) {
    throw core::InputError("RegistrationOptions.max_correspondence_distance: expected ≥ 0 m (0 = no limit)");
  }
  if (o.max_iterations < 1) throw core::InputError("RegistrationOptions.max_iterations: expected ≥ 1");
  if (!(o.relative_tolerance >= 0.0))
    throw core::InputError("RegistrationOptions.relative_tolerance: expected ≥ 0");
  if (o.patience < 1) throw core::InputError("RegistrationOptions.patience: expected ≥ 1");
  if (o.plane_neighbours < 3) throw core::InputError("RegistrationOptions.plane_neighbours: expected ≥ 3");
  if (!(o.max_step >= 0.0))
    throw core::InputError("RegistrationOptions.max_step: expected ≥ 0 m (0 = automatic)");
}

// Everything that stays fixed over the iterations.
struct Setup {
  std::vector<fem::Index> free_surface;  // free surface nodes
  Eigen::VectorXd node_area;             // rest area per node (m²), 0 off the surface
  double cloud_area = 0.0;               // area represented by one cloud point (m²)
  double k = 0.0;                        // spring stiffness (Pa/m)
  double max_step = 0.0;                 // m
  // Position in the CSC values of K(3k + d, 3k + d): the 3×3 diagonal
  // block of free node k is values[diagonal[3k + d] + (i − d)], i ≥ d.
  std::vector<int> diagonal;
};

Setup make_setup(const fem::Model& model, const fem::SurfaceMesh& surface, Eigen::Index cloud_size,
                 const RegistrationOptions& o) {
  Setup s;
  const auto& mesh = model.mesh();
  s.node_area = Eigen::VectorXd::Zero(mesh.num_nodes());
  double area = 0.0;
  for (std::size_t t = 0; t < surface.triangles.size(); ++t) {
    const double at = surface.triangle_areas[static_cast<Eigen::Index>(t)];
    area += at;
    for (const fem::Index n : surface.triangles[t]) s.node_area[n] += at / 3.0;
  }
  for (const fem::Index n : surface.nodes) {
    if (!model.is_constrained(n)) s.free_surface.push_back(n);
  }
  s.cloud_area = area / static_cast<double>(cloud_size);
  s.k = o.spring_stiffness * model.material().young_modulus / cloud::bounding_box(mesh.nodes).diagonal();
  s.max_step = o.max_step > 0.0 ? o.max_step : 0.5 * model.edge_length();
  s.diagonal.resize(static_cast<std::size_t>(model.num_dofs()));
  for (int d = 0; d < model.num_dofs(); ++d) {
    const int p = model.col_ptr()[static_cast<std::size_t>(d)];
    // Lower-triangle CSC with sorted rows and contiguous 3×3 blocks: each
    // column starts at its diagonal, then the rest of its node's block.
    for (int i = d; i < 3 * (d / 3) + 3; ++i) {
      SOFTGRASP_INVARIANT(model.row_idx()[static_cast<std::size_t>(p + i - d)] == i);
    }
    s.diagonal[static_cast<std::size_t>(d)] = p;
  }
  return s;
}

// Correspondences at positions x: spring forces and stiffness blocks on the
// free nodes, and the Chamfer distance of this state (same queries).
struct Springs {
  Eigen::Matrix3Xd force;                  // N
  std::vector<Eigen::Matrix3d> stiffness;  // N/m, per node
  cloud::ChamferResult chamfer;
  // ½ (mean cloud → surface distance + mean node → cloud-plane distance)
  // (m): the Chamfer distance without the floor that the nearest *point*
  // distance from a node to a discrete cloud has (≈ half the cloud spacing).
  double fit = 0.0;
};

void evaluate(const fem::Model& model, const Setup& s, const RegistrationOptions& o,
              const cloud::KdTree& cloud, const cloud::LocalPlanes& planes,
              const cloud::SurfaceLocator& locator, const fem::SurfaceMesh& surface,
              const Eigen::Matrix3Xd& x, Springs& out) {
  out.force.setZero();
  for (auto& b : out.stiffness) b.setZero();
  const double limit2 = o.max_correspondence_distance > 0.0
                            ? o.max_correspondence_distance * o.max_correspondence_distance
                            : std::numeric_limits<double>::infinity();
  // Mesh → cloud, point-to-plane against the cloud's local plane at the
  // nearest cloud point; and the mesh side of the Chamfer distance (all
  // surface nodes, fixed ones included: they are part of the shape).
  double sum = 0.0;
  double worst = 0.0;
  double plane_sum = 0.0;
  for (const fem::Index n : surface.nodes) {
    const cloud::KdTree::Neighbor nn = cloud.nearest(x.col(n));
    const double d = std::sqrt(nn.squared_distance);
    sum += d;
    worst = std::max(worst, d);
    const Eigen::Vector3d normal = planes.normals.col(nn.index);
    // The plane through the nearest cloud point itself, not through its
    // neighbourhood centroid: that centroid lies inside a convex feature
    // (MLS shrinkage) and would pull a tip of the organ in.
    const double gap = normal.dot(cloud.points().col(nn.index) - x.col(n));
    plane_sum += std::abs(gap);
    if (model.is_constrained(n) || o.mesh_to_cloud_weight == 0.0 || nn.squared_distance > limit2) continue;
    const double kn = s.k * o.mesh_to_cloud_weight * s.node_area[n];
    out.force.col(n) += kn * gap * normal;
    out.stiffness[static_cast<std::size_t>(n)] += kn * normal * normal.transpose();
  }
  out.chamfer.b_to_a = sum / static_cast<double>(surface.nodes.size());
  out.chamfer.max_b_to_a = worst;
  // Cloud → mesh, to the exact closest surface point (so along the surface
  // normal inside a triangle), spread by the barycentric weights.
  sum = 0.0;
  worst = 0.0;
  const double kc = s.k * o.cloud_to_mesh_weight * s.cloud_area;
  const auto& y = cloud.points();
  for (Eigen::Index j = 0; j < y.cols(); ++j) {
    const cloud::SurfaceHit hit = locator.closest(y.col(j));
    const double d = std::sqrt(hit.squared_distance);
    sum += d;
    worst = std::max(worst, d);
    if (kc == 0.0 || hit.squared_distance > limit2) continue;
    const Eigen::Vector3d f = kc * (Eigen::Vector3d(y.col(j)) - hit.position);
    const Eigen::Vector3d normal = locator.triangle_normal(hit.point.triangle);
    const Eigen::Matrix3d nn_t = kc * normal * normal.transpose();
    for (int a = 0; a < 3; ++a) {
      const fem::Index n = hit.point.nodes[static_cast<std::size_t>(a)];
      const double b = hit.point.barycentric[a];
      if (model.is_constrained(n) || b <= 0.0) continue;
      out.force.col(n) += b * f;
      // Row sum of the exact (b bᵀ) ⊗ (n nᵀ) block: b_a n nᵀ (see the header).
      out.stiffness[static_cast<std::size_t>(n)] += b * nn_t;
    }
  }
  out.chamfer.a_to_b = sum / static_cast<double>(y.cols());
  out.chamfer.max_a_to_b = worst;
  out.chamfer.distance = 0.5 * (out.chamfer.a_to_b + out.chamfer.b_to_a);
  out.fit = 0.5 * (out.chamfer.a_to_b + plane_sum / static_cast<double>(surface.nodes.size()));
}

}  // namespace

std::string_view to_string(RegistrationStop stop) {
  switch (stop) {
    case RegistrationStop::kConverged:
      return "converged";
    case RegistrationStop::kMaxIterations:
      return "stopped at the iteration limit";
    case RegistrationStop::kSolverFailed:
      return "stopped: the FEM solve failed";
  }
  return "?";
}

RegistrationResult register_deformable(const fem::Model& model, const fem::SurfaceMesh& surface,
                                       const Eigen::Matrix3Xd& current, const Eigen::Matrix3Xd& cloud,
                                       const RegistrationOptions& options) {
  check_options(options);
  if (cloud.cols() < 3) throw core::InputError("registration: the point cloud needs at least 3 points");
  if (!cloud.allFinite()) throw core::InputError("registration: the point cloud has a non-finite coordinate");
  if (current.cols() != model.num_nodes() || !current.allFinite()) {
    throw core::InputError(
        fmt::format("registration: current positions must be 3 × {} and finite (got 3 × {})",
                    model.num_nodes(), current.cols()));
  }
  if (surface.triangles.empty() || surface.nodes.empty())
    throw core::InputError("registration: the surface is empty");

  const Setup s = make_setup(model, surface, cloud.cols(), options);
  const cloud::KdTree tree(cloud);
  cloud::SurfaceLocator locator(surface, current);
  fem::Workspace ws(model);
  ws.positions() = current;

  RegistrationResult result;
  result.stiffness = s.k;
  // The load that holds the current state (zero at rest).
  Eigen::VectorXd hold(model.num_dofs());
  if (fem::assemble(model, ws, false) != fem::StepStatus::kOk) {
    throw core::InputError(
        "registration: the current positions invert an element (cannot assemble the FE model)");
  }
  fem::gather_free(model, ws.internal_forces(), hold);

  const cloud::LocalPlanes planes =
      cloud::fit_local_planes(tree, std::min<int>(options.plane_neighbours, static_cast<int>(cloud.cols())));
  Springs springs{
      Eigen::Matrix3Xd::Zero(3, model.num_nodes()),
      std::vector<Eigen::Matrix3d>(static_cast<std::size_t>(model.num_nodes()), Eigen::Matrix3d::Zero()),
      {}};
  Eigen::VectorXd rhs(model.num_dofs());
  Eigen::VectorXd f_int(model.num_dofs());
  Eigen::VectorXd f_spring(model.num_dofs());
  Eigen::VectorXd dx(model.num_dofs());
  Eigen::Matrix3Xd best = current;
  double best_fit = std::numeric_limits<double>::infinity();
  int best_iteration = 0;
  result.stop = RegistrationStop::kMaxIterations;

  for (int it = 0;; ++it) {
    const Eigen::Matrix3Xd& x = ws.positions();
    if (it > 0) locator.update(x);
    evaluate(model, s, options, tree, planes, locator, surface, x, springs);
    const double c = springs.fit;
    result.chamfer_history.push_back(springs.chamfer.distance);
    result.fit_history.push_back(c);
    if (it == 0) result.chamfer_before = springs.chamfer;
    if (c < best_fit) {
      best_fit = c;
      best = x;
      best_iteration = it;
      result.chamfer_after = springs.chamfer;
    }
    // Converged: the best value of the last `patience` iterates is not
    // better than the best before them by the relative tolerance.
    if (it >= options.patience) {
      const auto& h = result.fit_history;
      const auto split = h.end() - options.patience;
      const double before = *std::min_element(h.begin(), split);
      const double recent = *std::min_element(split, h.end());
      if (recent > before * (1.0 - options.relative_tolerance)) {
        result.stop = RegistrationStop::kConverged;
        break;
      }
    }
    if (it == options.max_iterations) break;

    // One Newton step with the correspondences frozen.
    if (fem::assemble(model, ws, true) != fem::StepStatus::kOk) {
      result.stop = RegistrationStop::kSolverFailed;
      result.message = "assembly failed (an element inverted)";
      break;
    }
    auto values = ws.stiffness_values();
    for (std::size_t k = 0; k < model.free_nodes().size(); ++k) {
      const Eigen::Matrix3d& b = springs.stiffness[static_cast<std::size_t>(model.free_nodes()[k])];
      for (int d = 0; d < 3; ++d) {
        for (int i = d; i < 3; ++i)
          values[static_cast<std::size_t>(s.diagonal[3 * k + d] + i - d)] += b(i, d);
      }
    }
    if (fem::factorize(model, ws) != fem::StepStatus::kOk) {
      result.stop = RegistrationStop::kSolverFailed;
      result.message = "factorisation of K + D_s failed (not positive definite)";
      break;
    }
    fem::gather_free(model, ws.internal_forces(), f_int);
    fem::gather_free(model, springs.force, f_spring);
    rhs = hold + f_spring - f_int;
    if (!ws.solver().solve(rhs.data(), dx.data(), 1)) {
      result.stop = RegistrationStop::kSolverFailed;
      result.message = "the linear solve failed";
      break;
    }
    double largest = 0.0;
    for (Eigen::Index k = 0; k < dx.size(); k += 3) largest = std::max(largest, dx.segment<3>(k).norm());
    const double scale = largest > s.max_step ? s.max_step / largest : 1.0;
    fem::scatter_add_free(model, dx, scale, ws.positions());
    result.iterations = it + 1;
  }

  result.positions = best;
  result.best_iteration = best_iteration;
  ws.positions() = best;
  (void)fem::assemble(model, ws, false);
  result.num_inverted = ws.num_inverted();
  const std::string detail = result.message.empty() ? std::string() : fmt::format(" ({})", result.message);
  result.message = fmt::format(
      "registration {}{} after {} iteration(s): Chamfer {:.3g} m → {:.3g} m (best at iterate {}), "
      "k = {:.3g} Pa/m{}",
      to_string(result.stop), detail, result.iterations, result.chamfer_before.distance,
      result.chamfer_after.distance, best_iteration, s.k,
      result.num_inverted > 0 ? fmt::format(", {} inverted element(s)", result.num_inverted) : std::string());
  return result;
}

}  // namespace softgrasp::planner
