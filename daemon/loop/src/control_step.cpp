#include "control_step.hpp"

#include <string_view>

namespace softgrasp::loop::detail {

control::Settings law_settings(double damping, const qp::Settings& qp) {
  control::Settings s;  // every limit on (the defaults)
  s.damping = damping;
  s.qp = qp;
  return s;
}

control::Limits law_limits(const config::SafetyLimits& safety, double step_bound_m) {
  control::Limits l;
  l.step_m = step_bound_m;
  l.displacement_m = safety.max_displacement_m;
  for (std::size_t d = 0; d < 3; ++d) {
    l.workspace_min_m[d] = safety.workspace_min_m[d];
    l.workspace_max_m[d] = safety.workspace_max_m[d];
  }
  l.grasp_force_n = safety.max_grasp_force_n;
  return l;
}

ControlStep::ControlStep(int num_features, int num_grasps, const control::Settings& settings,
                         const control::Limits& limits)
    : law_(control::Dimensions{num_features, num_grasps}, settings, limits),
      error_(Eigen::VectorXd::Zero(3 * static_cast<Eigen::Index>(num_features))) {}

bool ControlStep::run(const FeatureEstimator& features, ControllerModel& model, control::GraspState& grasp,
                      std::int64_t now_ns, std::uint64_t tick, ModeMachine& modes,
                      CycleOutputs& out) noexcept {
  const ComplianceSnapshot& snap = model.snapshot();
  features.error(model.positions(), error_);
  const control::Status status = law_.step(snap.jacobian, error_, grasp, &snap.w_gg_inverse);
  if (status == control::Status::kInvalidInput) {
    (void)modes.raise(Event::kFault, now_ns, out, "control QP: invalid data (non-finite J or error)");
    return false;
  }
  if (status != control::Status::kOk) {
    const std::string_view what = qp::to_string(law_.result().qp_status);
    (void)modes.raise(Event::kFault, now_ns, out, "control QP failed: %.*s", static_cast<int>(what.size()),
                      what.data());
    return false;
  }
  const std::uint32_t limited = law_.result().limited;
  if ((limited & control::limit::kStep) != 0) out.flags |= flags::kStepLimited;
  if ((limited & control::limit::kDisplacement) != 0) out.flags |= flags::kDisplacementLimited;
  if ((limited & control::limit::kWorkspace) != 0) out.flags |= flags::kWorkspaceLimited;
  if ((limited & control::limit::kForce) != 0) out.flags |= flags::kForceLimited;
  model.apply_force_increment(law_.result().force_increment, now_ns, tick);
  law_.advance(grasp);
  return true;
}

}  // namespace softgrasp::loop::detail
