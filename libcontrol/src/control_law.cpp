#include "softgrasp/control/control_law.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "softgrasp/qp/active_set_solver.hpp"

namespace softgrasp::control {
namespace {

bool positive(double v) { return std::isfinite(v) && v > 0.0; }

// The first invalid field of `limits` for `settings`, or nullptr.
const char* invalid_field(const Settings& settings, const Limits& limits) noexcept {
  if (!positive(limits.step_m)) return "step_m: expected a finite length > 0 m";
  if (settings.displacement_box && !positive(limits.displacement_m)) {
    return "displacement_m: expected a finite length > 0 m (displacement_box is on)";
  }
  if (settings.workspace_box) {
    for (std::size_t d = 0; d < 3; ++d) {
      if (!std::isfinite(limits.workspace_min_m[d]) || !std::isfinite(limits.workspace_max_m[d]) ||
          !(limits.workspace_min_m[d] < limits.workspace_max_m[d])) {
        return "workspace_min_m/workspace_max_m: expected finite bounds with min < max on every axis "
               "(workspace_box is on)";
      }
    }
  }
  if (settings.force_scaling && !positive(limits.grasp_force_n)) {
    return "grasp_force_n: expected a finite force > 0 N (force_scaling is on)";
  }
  return nullptr;
}

}  // namespace

std::string_view to_string(Status status) noexcept {
  switch (status) {
    case Status::kOk:
      return "ok";
    case Status::kInvalidInput:
      return "invalid_input";
    case Status::kQpFailed:
      return "qp_failed";
  }
  return "unknown";
}

void check_limits(const Settings& settings, const Limits& limits, std::string_view who) {
  if (const char* field = invalid_field(settings, limits)) {
    throw core::InputError(std::string(who) + ": " + field);
  }
}

double max_scale_in_ball(const Eigen::Vector3d& p, const Eigen::Vector3d& d, double r) noexcept {
  const double a = d.squaredNorm();
  if (a <= 0.0) return 1.0;
  const double b = p.dot(d);
  const double c = p.squaredNorm() - r * r;
  if (c > 0.0) return b < 0.0 ? std::min(1.0, -b / a) : 0.0;
  if ((p + d).squaredNorm() <= r * r) return 1.0;
  const double disc = std::max(0.0, b * b - a * c);
  return std::clamp((-b + std::sqrt(disc)) / a, 0.0, 1.0);
}

ControlLaw::ControlLaw(const Dimensions& dimensions, const Settings& settings, const Limits& limits)
    : dimensions_(dimensions), settings_(settings), limits_(limits) {
  if (dimensions.num_features < 1) {
    throw core::InputError("control law: num_features: expected >= 1, got " +
                           std::to_string(dimensions.num_features));
  }
  if (dimensions.num_grasps < 1) {
    throw core::InputError("control law: num_grasps: expected >= 1, got " +
                           std::to_string(dimensions.num_grasps));
  }
  if (!std::isfinite(settings.damping) || settings.damping < 0.0) {
    throw core::InputError("control law: damping: expected a finite weight >= 0, got " +
                           std::to_string(settings.damping));
  }
  check_limits(settings, limits, "control law");
  const Eigen::Index ng = 3 * static_cast<Eigen::Index>(dimensions.num_grasps);
  qp_ = std::make_unique<qp::ActiveSetSolver>(qp::QpDimensions{ng, 0, 0}, settings.qp);
  q_ = Eigen::MatrixXd::Zero(ng, ng);
  c_ = Eigen::VectorXd::Zero(ng);
  lower_ = Eigen::VectorXd::Zero(ng);
  upper_ = Eigen::VectorXd::Zero(ng);
  workspace_side_ = Eigen::Matrix<std::int8_t, Eigen::Dynamic, 1>::Zero(ng);
  result_.step = Eigen::VectorXd::Zero(ng);
  result_.force_increment = Eigen::VectorXd::Zero(ng);
  // Warm the QP's solve path once (its first solve must not be on the loop).
  q_.setIdentity();
  lower_.setConstant(-1.0);
  upper_.setConstant(1.0);
  if (qp_->update_q(q_) && qp_->update_c(c_) && qp_->update_bounds(lower_, upper_)) (void)qp_->solve();
  qp_->reset_warm_start();
}

ControlLaw::ControlLaw(ControlLaw&&) noexcept = default;
ControlLaw& ControlLaw::operator=(ControlLaw&&) noexcept = default;
ControlLaw::~ControlLaw() = default;

GraspState ControlLaw::make_state() const {
  const Eigen::Index ng = 3 * static_cast<Eigen::Index>(dimensions_.num_grasps);
  return GraspState{Eigen::VectorXd::Zero(ng), Eigen::VectorXd::Zero(ng), Eigen::VectorXd::Zero(ng)};
}

bool ControlLaw::update_limits(const Limits& limits) noexcept {
  if (invalid_field(settings_, limits) != nullptr) return false;
  limits_ = limits;
  return true;
}

void ControlLaw::reset() noexcept {
  qp_->reset_warm_start();
  result_.step.setZero();
  result_.force_increment.setZero();
  result_.scale = 1.0;
  result_.limited = 0;
  result_.qp_status = qp::Status::solved;
}

void ControlLaw::advance(GraspState& state) const noexcept {
  state.position += result_.step;
  state.travel += result_.step;
  state.grasp_force += result_.force_increment;
}

void ControlLaw::assemble_box(const GraspState& state) noexcept {
  const double step = limits_.step_m;
  const double r = limits_.displacement_m;
  for (Eigen::Index i = 0; i < lower_.size(); ++i) {
    const auto d = static_cast<std::size_t>(i % 3);
    double lo = -step;
    double hi = step;
    if (settings_.displacement_box) {
      lo = std::max(lo, -r - state.travel[i]);
      hi = std::min(hi, r - state.travel[i]);
    }
    workspace_side_[i] = 0;
    if (settings_.workspace_box) {
      const double ws_lo = limits_.workspace_min_m[d] - state.position[i];
      const double ws_hi = limits_.workspace_max_m[d] - state.position[i];
      if (ws_lo > lo) {
        lo = ws_lo;
        workspace_side_[i] = -1;
      }
      if (ws_hi < hi) {
        hi = ws_hi;
        workspace_side_[i] = 1;
      }
    }
    if (lo > hi) lo = hi = 0.0;
    // A zero step stays feasible even when the state is outside a bound
    // (rounding, or a limit tightened): the QP is never infeasible, and a
    // step may only move back inside.
    lower_[i] = std::min(lo, 0.0);
    upper_[i] = std::max(hi, 0.0);
  }
}

double ControlLaw::common_scale(const GraspState& state, const Eigen::MatrixXd* w_gg_inverse) noexcept {
  Eigen::VectorXd& u = result_.step;
  double scale = 1.0;
  if (settings_.norm_scaling) {
    for (Eigen::Index a = 0; a < dimensions_.num_grasps; ++a) {
      const Eigen::Vector3d ua = u.segment<3>(3 * a);
      const double norm = ua.norm();
      if (norm > limits_.step_m) {
        scale = std::min(scale, limits_.step_m / norm);
        result_.limited |= limit::kStep;
      }
      if (!settings_.displacement_box) continue;
      const double sd = max_scale_in_ball(state.travel.segment<3>(3 * a), ua, limits_.displacement_m);
      if (sd < 1.0) {
        scale = std::min(scale, sd);
        result_.limited |= limit::kDisplacement;
      }
    }
  }
  if (settings_.force_scaling) {
    Eigen::VectorXd& dlambda = result_.force_increment;
    dlambda.noalias() = *w_gg_inverse * u;
    for (Eigen::Index a = 0; a < dimensions_.num_grasps; ++a) {
      const double sf = max_scale_in_ball(state.grasp_force.segment<3>(3 * a), dlambda.segment<3>(3 * a),
                                          limits_.grasp_force_n);
      if (sf < 1.0) {
        scale = std::min(scale, sf);
        result_.limited |= limit::kForce;
      }
    }
  }
  return scale;
}

Status ControlLaw::step(const Eigen::MatrixXd& jacobian, const Eigen::VectorXd& error,
                        const GraspState& state, const Eigen::MatrixXd* w_gg_inverse) noexcept {
  const Eigen::Index n = q_.rows();
  result_.step.setZero();
  result_.force_increment.setZero();
  result_.scale = 1.0;
  result_.limited = 0;
  const Eigen::Index nf = 3 * static_cast<Eigen::Index>(dimensions_.num_features);
  const bool force_ok = !settings_.force_scaling ||
                        (w_gg_inverse != nullptr && w_gg_inverse->rows() == n && w_gg_inverse->cols() == n);
  if (jacobian.rows() != nf || jacobian.cols() != n || error.size() != nf || state.position.size() != n ||
      state.travel.size() != n || state.grasp_force.size() != n || !force_ok) {
    result_.qp_status = qp::Status::invalid_input;
    return Status::kInvalidInput;
  }

  // Q = JᵀJ + ρI and c = −Jᵀe by column dot products: J has 3 n_g (≤ a few)
  // columns, so this needs no GEMM blocking buffers (no allocation) and
  // sums in the same order whoever calls.
  for (Eigen::Index a = 0; a < n; ++a) {
    for (Eigen::Index b = a; b < n; ++b) q_(a, b) = q_(b, a) = jacobian.col(a).dot(jacobian.col(b));
    q_(a, a) += settings_.damping;
    c_[a] = -jacobian.col(a).dot(error);
  }
  assemble_box(state);
  if (!qp_->update_q(q_) || !qp_->update_c(c_) || !qp_->update_bounds(lower_, upper_)) {
    result_.qp_status = qp::Status::invalid_input;
    return Status::kInvalidInput;
  }
  const qp::SolveResult solved = qp_->solve();
  result_.qp_status = solved.status;
  if (!qp::is_solved(solved.status)) return Status::kQpFailed;

  Eigen::VectorXd& u = result_.step;
  u = qp_->x();
  if (settings_.workspace_box) {
    for (Eigen::Index i = 0; i < n; ++i) {
      const std::int8_t side = workspace_side_[i];
      if ((side < 0 && u[i] <= lower_[i] + 1e-15) || (side > 0 && u[i] >= upper_[i] - 1e-15)) {
        result_.limited |= limit::kWorkspace;
      }
    }
  }
  // One common scale keeps the direction of the joint step of all arms
  // (the QP's optimum), shortened until every ball holds.
  const double scale = common_scale(state, w_gg_inverse);
  u *= scale;
  result_.force_increment *= scale;
  result_.scale = scale;
  return Status::kOk;
}

}  // namespace softgrasp::control
