#include "softgrasp/fem/static_solver.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "softgrasp/core/error.hpp"
#include "softgrasp/fem/fem_step.hpp"

namespace softgrasp::fem {

std::string_view to_string(StaticStatus status) {
  switch (status) {
    case StaticStatus::kConverged:
      return "converged";
    case StaticStatus::kNotConverged:
      return "not converged";
    case StaticStatus::kInvertedElement:
      return "inverted element";
    case StaticStatus::kNotPositiveDefinite:
      return "tangent stiffness not positive definite";
    case StaticStatus::kLineSearchFailed:
      return "line search failed";
    case StaticStatus::kSolveFailed:
      return "linear solve failed";
  }
  return "unknown";
}

StaticSolver::StaticSolver(const Model& model)
    : model_(&model),
      applied_forces_(Eigen::Matrix3Xd::Zero(3, model.num_nodes())),
      target_forces_(Eigen::Matrix3Xd::Zero(3, model.num_nodes())),
      start_positions_(Eigen::Matrix3Xd::Zero(3, model.num_nodes())),
      step_backup_(Eigen::Matrix3Xd::Zero(3, model.num_nodes())),
      iterate_(Eigen::Matrix3Xd::Zero(3, model.num_nodes())),
      r_(Eigen::VectorXd::Zero(model.num_dofs())),
      dx_(Eigen::VectorXd::Zero(model.num_dofs())),
      scratch_(Eigen::VectorXd::Zero(model.num_dofs())) {}

bool StaticSolver::trial_valid(StepStatus s, const Workspace& ws, const StaticSettings& settings) const {
  if (s != StepStatus::kOk) return false;
  return settings.allow_inverted_elements || ws.num_inverted() == 0;
}

double StaticSolver::potential(const Model& model, const Workspace& ws) const {
  double work = 0.0;
  for (Index node : model.free_nodes()) {
    work += target_forces_.col(node).dot(ws.positions().col(node) - model.mesh().nodes.col(node));
  }
  return ws.strain_energy() - work;
}

double StaticSolver::residual(const Model& model, const Workspace& ws, double& reference) {
  const std::vector<Index>& free_nodes = model.free_nodes();
  double f_ext2 = 0.0;
  for (std::size_t k = 0; k < free_nodes.size(); ++k) {
    const Index node = free_nodes[k];
    r_.segment<3>(static_cast<Eigen::Index>(3 * k)) =
        target_forces_.col(node) - ws.internal_forces().col(node);
    f_ext2 += target_forces_.col(node).squaredNorm();
  }
  double reaction2 = 0.0;
  for (Index c : model.constrained_nodes()) reaction2 += ws.internal_forces().col(c).squaredNorm();
  reference = std::sqrt(std::max(f_ext2, reaction2));
  return r_.norm();
}

StaticSolver::NewtonOutcome StaticSolver::newton(const Model& model, Workspace& ws,
                                                 const StaticSettings& settings) {
  NewtonOutcome out;
  const CorotationalTangent tangent = settings.corotational_tangent;
  StepStatus s = assemble(model, ws, true, tangent);
  if (!trial_valid(s, ws, settings)) {
    out.status = StaticStatus::kInvertedElement;
    return out;
  }
  double reference = 0.0;
  double rnorm = residual(model, ws, reference);
  const double floor = 1e-12 * model.force_scale();
  double dx_norm = std::numeric_limits<double>::infinity();
  for (int it = 0;; ++it) {
    const double tol = std::max(settings.residual_tolerance * reference, floor);
    out.iterations = it;
    out.residual_norm = rnorm;
    out.relative_residual = reference > 0.0 ? rnorm / reference : 0.0;
    if (!std::isfinite(rnorm)) {
      out.status = StaticStatus::kNotConverged;
      return out;
    }
    if (rnorm <= tol) {
      double u2 = 0.0;
      for (Index node : model.free_nodes()) {
        u2 += (ws.positions().col(node) - model.mesh().nodes.col(node)).squaredNorm();
      }
      const bool dx_ok = dx_norm <= settings.displacement_tolerance * std::sqrt(u2) ||
                         dx_norm <= 1e-14 * model.edge_length();
      if (it == 0 || dx_ok || rnorm <= 1e-3 * tol) {
        out.status = StaticStatus::kConverged;
        return out;
      }
    }
    if (it >= settings.max_iterations) {
      out.status = StaticStatus::kNotConverged;
      return out;
    }
    s = factorize(model, ws);
    if (s == StepStatus::kNotPositiveDefinite && model.material().model == MaterialModel::kCorotational &&
        tangent == CorotationalTangent::kConsistent) {
      // Indefinite energy Hessian: take this step with SOFA's SPD tangent.
      s = assemble(model, ws, true, CorotationalTangent::kSofa);
      if (s == StepStatus::kOk) s = factorize(model, ws);
    }
    if (s == StepStatus::kNotPositiveDefinite) {
      out.status = StaticStatus::kNotPositiveDefinite;
      return out;
    }
    if (s != StepStatus::kOk || !ws.solver().solve(r_.data(), dx_.data(), 1)) {
      out.status = StaticStatus::kSolveFailed;
      return out;
    }
    iterate_ = ws.positions();
    const bool residual_already_ok = rnorm <= tol;
    const double pi0 = potential(model, ws);
    const double slope = r_.dot(dx_);  // −dΠ/dα at α = 0 (> 0 for SPD K)
    const double pi_roundoff =
        1e-12 * (std::abs(ws.strain_energy()) + std::abs(pi0 - ws.strain_energy())) + 1e-300;
    double alpha = 1.0;
    bool accepted = false;
    bool any_valid = false;
    for (int ls = 0; ls <= std::max(0, settings.max_line_search); ++ls) {
      ws.positions() = iterate_;
      scatter_add_free(model, dx_, alpha, ws.positions());
      s = assemble(model, ws, true, tangent);
      if (trial_valid(s, ws, settings)) {
        any_valid = true;
        double ref_new = 0.0;
        const double rn = residual(model, ws, ref_new);
        bool ok = residual_already_ok || settings.line_search == LineSearch::kNone;
        if (!ok && settings.line_search == LineSearch::kEnergy) {
          const double dpi = potential(model, ws) - pi0;
          ok = dpi <= -1e-4 * alpha * slope || (std::abs(dpi) <= pi_roundoff && rn < rnorm);
        } else if (!ok) {
          ok = rn <= (1.0 - 1e-4 * alpha) * rnorm;
        }
        if (ok) {
          rnorm = rn;
          reference = ref_new;
          accepted = true;
          break;
        }
      } else if (settings.line_search == LineSearch::kNone) {
        break;
      }
      alpha *= 0.5;
    }
    if (!accepted) {
      out.status = any_valid ? StaticStatus::kLineSearchFailed : StaticStatus::kInvertedElement;
      out.iterations = it + 1;
      return out;
    }
    dx_norm = alpha * dx_.norm();
  }
}

StaticReport StaticSolver::solve(const Model& model, Workspace& ws, const Eigen::Matrix3Xd& forces,
                                 const Eigen::Matrix3Xd& constrained_displacements,
                                 const StaticSettings& settings) {
  StaticReport report;
  const Index n = model.num_nodes();
  if (&model != model_ || &ws.model() != model_ || forces.cols() != n ||
      constrained_displacements.cols() != n) {
    report.status = StaticStatus::kSolveFailed;
    report.message = "StaticSolver::solve: model, workspace or load sizes do not match";
    return report;
  }
  Eigen::Matrix3Xd target = forces;
  for (Index c : model.constrained_nodes()) target.col(c).setZero();
  const Eigen::Matrix3Xd f_start = applied_forces_;
  start_positions_ = ws.positions();

  const double nominal = 1.0 / std::max(1, settings.load_steps);
  double dt = nominal;
  double t = 0.0;
  int successes = 0;
  StaticStatus last_failure = StaticStatus::kNotConverged;
  while (t < 1.0 - 1e-14) {
    dt = std::min(dt, 1.0 - t);
    const double t_try = (1.0 - (t + dt) < 1e-12) ? 1.0 : t + dt;
    step_backup_ = ws.positions();
    target_forces_ = f_start + t_try * (target - f_start);
    for (Index c : model.constrained_nodes()) {
      const Eigen::Vector3d goal = model.mesh().nodes.col(c) + constrained_displacements.col(c);
      ws.positions().col(c) = start_positions_.col(c) + t_try * (goal - start_positions_.col(c));
    }
    const NewtonOutcome o = newton(model, ws, settings);
    report.total_iterations += o.iterations;
    if (o.status == StaticStatus::kConverged) {
      t = t_try;
      applied_forces_ = target_forces_;
      report.steps.push_back({t, o.iterations, o.residual_norm, o.relative_residual});
      report.load_factor = t;
      report.residual_norm = o.residual_norm;
      report.relative_residual = o.relative_residual;
      if (++successes >= 2 && dt < nominal) {
        dt = std::min(2.0 * dt, nominal);
        successes = 0;
      }
      continue;
    }
    ws.positions() = step_backup_;
    last_failure = o.status;
    successes = 0;
    ++report.step_cuts;
    dt *= 0.5;
    if (report.step_cuts > settings.max_step_cuts) {
      (void)assemble(model, ws, true);  // leave ws consistent with the accepted state
      report.status = last_failure;
      report.message = fmt::format(
          "static solve failed: {} at load factor {:.6g} (increment {:.3g}) after {} cuts and {} Newton "
          "iterations; "
          "reached load factor {:.6g}",
          to_string(last_failure), t_try, 2.0 * dt, report.step_cuts, report.total_iterations, t);
      return report;
    }
  }
  report.status = StaticStatus::kConverged;
  report.message =
      fmt::format("converged: {} load increment(s), {} Newton iteration(s), {} cut(s), |r| = {:.3e} N",
                  report.steps.size(), report.total_iterations, report.step_cuts, report.residual_norm);
  return report;
}

StaticResult solve_static(const TetMesh& mesh, const MaterialParams& material,
                          std::span<const Index> fixed_nodes, const Loads& loads,
                          const StaticSettings& settings) {
  const Index n = mesh.num_nodes();
  const std::string source = mesh.source.empty() ? std::string("mesh") : mesh.source;
  auto tag_of = [&](Index i) {
    return static_cast<std::size_t>(i) < mesh.node_tags.size() ? mesh.node_tags[static_cast<std::size_t>(i)]
                                                               : static_cast<Tag>(i + 1);
  };
  auto check_index = [&](Index i, const char* what) {
    if (i < 0 || i >= n) {
      throw core::InputError(
          fmt::format("{}: {} node index {} is out of range (the mesh has {} nodes)", source, what, i, n));
    }
  };
  // 0 free, 1 fixed, 2 prescribed
  std::vector<char> kind(static_cast<std::size_t>(n), 0);
  std::vector<Index> constrained;
  for (Index f : fixed_nodes) {
    check_index(f, "fixed");
    kind[static_cast<std::size_t>(f)] = 1;
    constrained.push_back(f);
  }
  Eigen::Matrix3Xd u = Eigen::Matrix3Xd::Zero(3, n);
  for (const NodalDisplacement& d : loads.displacements) {
    check_index(d.node, "prescribed-displacement");
    if (!d.displacement.allFinite()) {
      throw core::InputError(
          fmt::format("{}: prescribed displacement of node {} is not finite", source, tag_of(d.node)));
    }
    char& k = kind[static_cast<std::size_t>(d.node)];
    if (k == 1) {
      throw core::InputError(fmt::format("{}: node {} is both fixed and given a prescribed displacement",
                                         source, tag_of(d.node)));
    }
    if (k == 2) {
      throw core::InputError(
          fmt::format("{}: node {} has two prescribed displacements", source, tag_of(d.node)));
    }
    k = 2;
    u.col(d.node) = d.displacement;
    constrained.push_back(d.node);
  }
  Eigen::Matrix3Xd f = Eigen::Matrix3Xd::Zero(3, n);
  for (const NodalForce& load : loads.forces) {
    check_index(load.node, "loaded");
    if (!load.force.allFinite()) {
      throw core::InputError(fmt::format("{}: force on node {} is not finite", source, tag_of(load.node)));
    }
    if (kind[static_cast<std::size_t>(load.node)] != 0) {
      throw core::InputError(fmt::format(
          "{}: a force is applied to node {}, which is {}; it would be taken by the support", source,
          tag_of(load.node),
          kind[static_cast<std::size_t>(load.node)] == 1 ? "fixed" : "given a prescribed displacement"));
    }
    f.col(load.node) += load.force;
  }
  const Model model(mesh, material, constrained);
  Workspace ws(model);
  StaticSolver solver(model);
  StaticResult result;
  static_cast<StaticReport&>(result) = solver.solve(model, ws, f, u, settings);
  result.displacement = ws.displacements();
  return result;
}

}  // namespace softgrasp::fem
