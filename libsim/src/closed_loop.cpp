#include "softgrasp/sim/closed_loop.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <chrono>
#include <cmath>

#include "softgrasp/core/error.hpp"
#include "softgrasp/core/text.hpp"
#include "softgrasp/fem/fem_step.hpp"
#include "softgrasp/planner/candidate_compliance.hpp"

namespace softgrasp::sim {
namespace {

using Clock = std::chrono::steady_clock;

double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

void check_not_fixed(const fem::TetMesh& mesh, std::span<const fem::Index> fixed,
                     std::span<const fem::Index> grasps, std::string_view who) {
  if (grasps.empty()) throw core::InputError(fmt::format("{}: expected at least one grasp node", who));
  for (const fem::Index g : grasps) {
    if (g < 0 || g >= mesh.num_nodes()) {
      throw core::InputError(fmt::format("{}: grasp node index {} is out of range (the mesh has {} nodes)",
                                         who, g, mesh.num_nodes()));
    }
    if (std::find(fixed.begin(), fixed.end(), g) != fixed.end()) {
      throw core::InputError(fmt::format("{}: grasp node {} is a fixed node (expected a free node)", who,
                                         mesh.node_tags[static_cast<std::size_t>(g)]));
    }
  }
}

cloud::ChamferResult feature_chamfer(const Eigen::VectorXd& observed, const Eigen::VectorXd& target) {
  const Eigen::Index n = observed.size() / 3;
  const Eigen::Matrix3Xd a = Eigen::Map<const Eigen::Matrix3Xd>(observed.data(), 3, n);
  const Eigen::Matrix3Xd b = Eigen::Map<const Eigen::Matrix3Xd>(target.data(), 3, n);
  return cloud::chamfer_distance(a, b);
}

}  // namespace

std::string_view to_string(ControlStatus status) {
  switch (status) {
    case ControlStatus::kOk:
      return "ok";
    case ControlStatus::kModelFailed:
      return "model_failed";
    case ControlStatus::kQpFailed:
      return "qp_failed";
    case ControlStatus::kInvalidArgument:
      return "invalid_argument";
  }
  return "unknown";
}

std::string_view to_string(LoopStop stop) {
  switch (stop) {
    case LoopStop::kConverged:
      return "converged";
    case LoopStop::kStalled:
      return "stalled";
    case LoopStop::kMaxSteps:
      return "max_steps";
    case LoopStop::kWorldFailed:
      return "world_failed";
    case LoopStop::kControllerFailed:
      return "controller_failed";
  }
  return "unknown";
}

// ---------------------------------------------------------------- controller

control::Settings law_settings(const ControllerSettings& settings) {
  control::Settings s;
  s.damping = settings.damping;
  s.displacement_box = settings.max_travel > 0.0;
  // The paper's step QP has the step box only: the workspace box and the
  // norm and grasp-force scalings are the cell's safety limits (docs/loop.md).
  s.workspace_box = false;
  s.norm_scaling = false;
  s.force_scaling = false;
  s.qp = settings.qp;
  return s;
}

namespace {

void check_settings(const ControllerSettings& settings) {
  if (!std::isfinite(settings.step_bound) || settings.step_bound < 0.0) {
    throw core::InputError(
        fmt::format("controller: step_bound: expected a finite length >= 0 m, got {}", settings.step_bound));
  }
  if (!std::isfinite(settings.damping) || settings.damping < 0.0) {
    throw core::InputError(
        fmt::format("controller: damping: expected a finite weight >= 0, got {}", settings.damping));
  }
  if (!std::isfinite(settings.max_travel) || settings.max_travel < 0.0) {
    throw core::InputError(
        fmt::format("controller: max_travel: expected a finite length >= 0 m, got {}", settings.max_travel));
  }
}

std::unique_ptr<fem::Model> checked_model(const fem::TetMesh& mesh, const fem::MaterialParams& material,
                                          std::span<const fem::Index> fixed_nodes,
                                          const std::vector<fem::ConstraintPoint>& features,
                                          std::span<const fem::Index> grasp_nodes,
                                          const ControllerSettings& settings) {
  check_not_fixed(mesh, fixed_nodes, grasp_nodes, "controller");
  if (features.empty()) throw core::InputError("controller: expected at least one feature point");
  check_settings(settings);
  return std::make_unique<fem::Model>(mesh, material, fixed_nodes);
}

control::Limits law_limits(const ControllerSettings& settings, const fem::Model& model) {
  control::Limits l;
  l.step_m = settings.step_bound > 0.0 ? settings.step_bound : 0.25 * model.edge_length();
  l.displacement_m = settings.max_travel;
  return l;
}

}  // namespace

GraspController::GraspController(const fem::TetMesh& mesh, const fem::MaterialParams& material,
                                 std::span<const fem::Index> fixed_nodes,
                                 std::vector<fem::ConstraintPoint> features,
                                 std::span<const fem::Index> grasp_nodes, const ControllerSettings& settings)
    : model_(checked_model(mesh, material, fixed_nodes, features, grasp_nodes, settings)),
      law_(control::Dimensions{static_cast<int>(features.size()), static_cast<int>(grasp_nodes.size())},
           law_settings(settings), law_limits(settings, *model_)),
      grasp_(law_.make_state()) {
  std::vector<fem::ConstraintPoint> grasps;
  for (const fem::Index g : grasp_nodes) grasps.push_back(fem::ConstraintPoint::at_node(g));
  workspace_ = std::make_unique<fem::Workspace>(*model_);
  compliance_ =
      std::make_unique<fem::Compliance>(*model_, *workspace_, std::move(features), std::move(grasps));
  const Eigen::Index nf = 3 * compliance_->num_features();
  error_ = Eigen::VectorXd::Zero(nf);
  residual_ = Eigen::VectorXd::Zero(nf);
  // Warm the per-step path once at rest (CHOLMOD arena, solve workspace).
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(nf);
  (void)step(zero, zero);
  reset();
}

GraspController::GraspController(GraspController&&) noexcept = default;
GraspController& GraspController::operator=(GraspController&&) noexcept = default;
GraspController::~GraspController() = default;

void GraspController::set_step_bound(double bound) noexcept {
  control::Limits l = law_.limits();
  l.step_m = bound;
  (void)law_.update_limits(l);  // refused (kept) unless finite and > 0
}

ControlStatus GraspController::step(const Eigen::Ref<const Eigen::VectorXd>& observed,
                                    const Eigen::Ref<const Eigen::VectorXd>& target) noexcept {
  if (observed.size() != error_.size() || target.size() != error_.size())
    return ControlStatus::kInvalidArgument;
  model_status_ = fem::control_step(*model_, *workspace_, *compliance_);
  if (model_status_ != fem::StepStatus::kOk) return ControlStatus::kModelFailed;
  const Eigen::MatrixXd& j = compliance_->jacobian();
  error_ = target - observed;
  if (law_.step(j, error_, grasp_) != control::Status::kOk) return ControlStatus::kQpFailed;
  residual_.noalias() = j * law_.result().step;
  residual_ -= error_;
  predicted_error_ = residual_.squaredNorm();
  return ControlStatus::kOk;
}

ControlStatus GraspController::propagate() noexcept {
  model_status_ = compliance_->apply_grasp_displacement(*model_, *workspace_, law_.result().step);
  if (model_status_ != fem::StepStatus::kOk) return ControlStatus::kModelFailed;
  law_.advance(grasp_);
  return ControlStatus::kOk;
}

ControlStatus GraspController::sync(const Eigen::Matrix3Xd& positions) noexcept {
  if (positions.cols() != workspace_->positions().cols()) return ControlStatus::kInvalidArgument;
  workspace_->positions() = positions;
  law_.advance(grasp_);
  return ControlStatus::kOk;
}

void GraspController::reset() noexcept {
  workspace_->reset_positions();
  grasp_.position.setZero();
  grasp_.close_grasp();
  predicted_error_ = 0.0;
  law_.reset();
}

// --------------------------------------------------------------------- world

TissueWorld::TissueWorld(const fem::TetMesh& mesh, const fem::MaterialParams& material,
                         std::span<const fem::Index> fixed_nodes, std::span<const fem::Index> grasp_nodes,
                         const fem::StaticSettings& settings)
    : grasp_nodes_(grasp_nodes.begin(), grasp_nodes.end()), settings_(settings) {
  check_not_fixed(mesh, fixed_nodes, grasp_nodes, "world");
  std::vector<fem::Index> constrained(fixed_nodes.begin(), fixed_nodes.end());
  constrained.insert(constrained.end(), grasp_nodes.begin(), grasp_nodes.end());
  model_ = std::make_unique<fem::Model>(mesh, material, constrained);
  workspace_ = std::make_unique<fem::Workspace>(*model_);
  solver_ = std::make_unique<fem::StaticSolver>(*model_);
  forces_ = Eigen::Matrix3Xd::Zero(3, mesh.num_nodes());
  prescribed_ = Eigen::Matrix3Xd::Zero(3, mesh.num_nodes());
  grasp_displacement_ = Eigen::VectorXd::Zero(3 * static_cast<Eigen::Index>(grasp_nodes_.size()));
}

TissueWorld::TissueWorld(TissueWorld&&) noexcept = default;
TissueWorld& TissueWorld::operator=(TissueWorld&&) noexcept = default;
TissueWorld::~TissueWorld() = default;

fem::StaticReport TissueWorld::move_grasps(const Eigen::Ref<const Eigen::VectorXd>& delta) {
  if (delta.size() != grasp_displacement_.size()) {
    fem::StaticReport r;
    r.status = fem::StaticStatus::kSolveFailed;
    r.message = fmt::format("world: expected {} grasp displacement entries, got {}",
                            grasp_displacement_.size(), delta.size());
    return r;
  }
  grasp_displacement_ += delta;
  for (std::size_t g = 0; g < grasp_nodes_.size(); ++g) {
    prescribed_.col(grasp_nodes_[g]) = grasp_displacement_.segment<3>(3 * static_cast<Eigen::Index>(g));
  }
  fem::StaticReport r = solver_->solve(*model_, *workspace_, forces_, prescribed_, settings_);
  newton_iterations_ += r.total_iterations;
  return r;
}

void TissueWorld::point_positions(std::span<const fem::ConstraintPoint> points,
                                  Eigen::Ref<Eigen::VectorXd> out) const {
  for (std::size_t p = 0; p < points.size(); ++p) {
    out.segment<3>(3 * static_cast<Eigen::Index>(p)) = points[p].position(workspace_->positions());
  }
}

// ---------------------------------------------------------------- the loop

std::vector<fem::Index> parse_grasp_tags(const fem::Scene& scene, std::string_view text,
                                         std::string_view what) {
  std::vector<fem::Index> nodes;
  std::string_view rest = text;
  while (true) {
    const auto comma = rest.find(',');
    std::string_view item = rest.substr(0, comma);
    while (!item.empty() && item.front() == ' ') item.remove_prefix(1);
    while (!item.empty() && item.back() == ' ') item.remove_suffix(1);
    fem::Tag tag = 0;
    const auto [ptr, ec] = std::from_chars(item.data(), item.data() + item.size(), tag);
    if (item.empty() || ec != std::errc() || ptr != item.data() + item.size()) {
      throw core::InputError(
          fmt::format("{} {}: {} is not a node tag (expected TAG or TAG,TAG: mesh node tags)", what,
                      core::quote_token(text), core::quote_token(item)));
    }
    const auto node = scene.mesh.node_index(tag);
    if (!node) {
      throw core::InputError(fmt::format("{} {}: node tag {} is not in the mesh {}", what,
                                         core::quote_token(text), tag, scene.mesh_path.string()));
    }
    nodes.push_back(*node);
    if (comma == std::string_view::npos) break;
    rest.remove_prefix(comma + 1);
  }
  planner::check_grasp_nodes(scene, nodes, what);
  return nodes;
}

ClosedLoopResult simulate_closed_loop(const fem::Scene& scene, const planner::FeatureTarget& target,
                                      std::span<const fem::Index> grasp_nodes,
                                      const ClosedLoopOptions& options,
                                      const Eigen::Matrix3Xd* target_cloud) {
  const auto t0 = Clock::now();
  planner::check_grasp_nodes(scene, grasp_nodes, "grasp");
  if (target.size() < 1)
    throw core::InputError(fmt::format("{}: the target has no feature point", target.source));
  if (options.max_steps < 1) {
    throw core::InputError(fmt::format("closed loop: max_steps: expected >= 1, got {}", options.max_steps));
  }
  if (options.window < 1)
    throw core::InputError(fmt::format("closed loop: window: expected >= 1, got {}", options.window));
  if (!std::isfinite(options.tolerance) || options.tolerance < 0.0) {
    throw core::InputError(
        fmt::format("closed loop: tolerance: expected a finite number >= 0, got {}", options.tolerance));
  }
  if (!std::isfinite(options.world_stiffness_scale) || options.world_stiffness_scale <= 0.0) {
    throw core::InputError(
        fmt::format("closed loop: world_stiffness_scale: expected a finite factor > 0, got {}",
                    options.world_stiffness_scale));
  }
  if (target_cloud != nullptr && target_cloud->cols() == 0) {
    throw core::InputError(fmt::format("{}: the target cloud is empty", target.source));
  }

  const std::vector<fem::ConstraintPoint> features = target.constraint_points();
  fem::MaterialParams world_material = scene.material;
  world_material.model = options.world_material;
  world_material.young_modulus *= options.world_stiffness_scale;
  GraspController controller(scene.mesh, scene.material, scene.fixed_nodes, features, grasp_nodes,
                             options.controller);
  TissueWorld world(scene.mesh, world_material, scene.fixed_nodes, grasp_nodes, options.world);
  const double initial_step_bound = controller.step_bound();

  ClosedLoopResult out;
  out.grasp_nodes.assign(grasp_nodes.begin(), grasp_nodes.end());
  out.grasp_tags = scene.tags_of(out.grasp_nodes);
  out.num_features = target.size();
  const double nf = static_cast<double>(target.size());
  const Eigen::VectorXd goal = target.target_stacked();
  Eigen::VectorXd observed(goal.size());
  world.point_positions(features, observed);
  const auto chamfer_now = [&] {
    if (target_cloud != nullptr)
      return cloud::chamfer_to_surface(*target_cloud, scene.surface, world.positions());
    return feature_chamfer(observed, goal);
  };
  out.chamfer_against_cloud = target_cloud != nullptr;
  out.chamfer_initial = chamfer_now();
  out.error_history.push_back((observed - goal).squaredNorm());

  while (true) {
    const double e = out.error_history.back();
    if (e / nf <= options.converged_mean_error) {
      out.stop = LoopStop::kConverged;
      out.message = fmt::format("e_s = {:.3e} m^2 <= {:.3e} m^2", e / nf, options.converged_mean_error);
      break;
    }
    if (out.steps >= options.window) {
      const auto& h = out.error_history;
      const double best_now = *std::min_element(h.begin(), h.end());
      const double best_before = *std::min_element(h.begin(), h.end() - options.window);
      if (best_before - best_now <= options.tolerance * best_before) {
        out.stop = LoopStop::kStalled;
        out.message = fmt::format("best e_f improved by {:.3g} % over the last {} steps (< {:.3g} %)",
                                  100.0 * (best_before - best_now) / best_before, options.window,
                                  100.0 * options.tolerance);
        break;
      }
    }
    if (out.steps >= options.max_steps) {
      out.stop = LoopStop::kMaxSteps;
      out.message = fmt::format("step limit {} reached", options.max_steps);
      break;
    }
    const auto tc = Clock::now();
    ControlStatus cs = controller.step(observed, goal);
    out.controller_ms += ms_since(tc);
    if (cs != ControlStatus::kOk) {
      out.stop = LoopStop::kControllerFailed;
      out.message =
          fmt::format("controller step {}: {} (fem: {}, qp: {})", out.steps, to_string(cs),
                      fem::to_string(controller.model_status()), qp::to_string(controller.qp_status()));
      break;
    }
    const auto tw = Clock::now();
    const fem::StaticReport report = world.move_grasps(controller.delta_grasp());
    out.world_ms += ms_since(tw);
    if (!report.converged()) {
      out.stop = LoopStop::kWorldFailed;
      out.message = fmt::format("world solve at step {}: {}: {}", out.steps, fem::to_string(report.status),
                                report.message);
      break;
    }
    const auto tu = Clock::now();
    cs = options.update == ControllerUpdate::kModelPropagation ? controller.propagate()
                                                               : controller.sync(world.positions());
    out.controller_ms += ms_since(tu);
    ++out.steps;
    world.point_positions(features, observed);
    out.error_history.push_back((observed - goal).squaredNorm());
    const std::size_t k = out.error_history.size();
    if (options.adaptive_step && out.error_history[k - 1] > out.error_history[k - 2] &&
        controller.step_bound() > initial_step_bound / 64.0) {
      controller.set_step_bound(0.5 * controller.step_bound());
      ++out.step_bound_cuts;
    }
    if (cs != ControlStatus::kOk) {
      out.stop = LoopStop::kControllerFailed;
      out.message = fmt::format("controller update at step {}: {} (fem: {})", out.steps, to_string(cs),
                                fem::to_string(controller.model_status()));
      break;
    }
  }

  const auto& h = out.error_history;
  out.initial_error = h.front();
  out.terminal_error = h.back();
  out.terminal_mean_error = out.terminal_error / nf;
  const auto best = std::min_element(h.begin(), h.end());
  out.best_error = *best;
  out.best_step = static_cast<int>(best - h.begin());
  out.chamfer_terminal = chamfer_now();
  out.grasp_travel = controller.grasp_travel();
  out.final_positions = world.positions();
  out.world_newton_iterations = world.newton_iterations();
  out.elapsed_ms = ms_since(t0);
  return out;
}

}  // namespace softgrasp::sim
