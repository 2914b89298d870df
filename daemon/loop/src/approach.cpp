#include "approach.hpp"

#include <utility>

#include "cycle_math.hpp"

namespace softgrasp::loop::detail {

Approach::Approach(double max_step_m, double tolerance_m, double grasp_timeout_s,
                   std::vector<std::uint32_t> grasp_ids)
    : max_step_m_(max_step_m),
      tolerance_m_(tolerance_m),
      grasp_timeout_s_(grasp_timeout_s),
      grasp_ids_(std::move(grasp_ids)),
      targets_(Eigen::VectorXd::Zero(3 * static_cast<Eigen::Index>(grasp_ids_.size()))) {}

void Approach::begin(const CycleInputs& in, const Eigen::VectorXd& grasp_points,
                     Eigen::VectorXd& setpoints) noexcept {
  for (std::size_t k = 0; k < grasp_ids_.size(); ++k) {
    setpoints.segment<3>(3 * static_cast<Eigen::Index>(k)) = to_eigen(in.arm[k]->gripper_position_m);
  }
  targets_ = grasp_points;
  phase_ = Phase::kMoving;
  closing_since_ns_ = 0;
}

Approach::Outcome Approach::tick(const CycleInputs& in, Eigen::VectorXd& setpoints, ModeMachine& modes,
                                 CycleOutputs& out) noexcept {
  const int num_arms = static_cast<int>(grasp_ids_.size());
  bool arrived = true;
  for (int a = 0; a < num_arms; ++a) {
    const auto k = static_cast<std::size_t>(a);
    auto setpoint = setpoints.segment<3>(3 * a);
    const Eigen::Vector3d target = targets_.segment<3>(3 * a);
    const Eigen::Vector3d d = target - setpoint;
    const double n = d.norm();
    if (n > max_step_m_) {
      setpoint += d * (max_step_m_ / n);
      arrived = false;
    } else {
      setpoint = target;
    }
    const Eigen::Vector3d p = to_eigen(in.arm[k]->gripper_position_m);
    if ((p - target).norm() > tolerance_m_) arrived = false;
  }
  if (phase_ == Phase::kMoving) {
    if (!arrived) return Outcome::kMoving;
    phase_ = Phase::kClosing;
    closing_since_ns_ = in.now_ns;
    return Outcome::kClosing;
  }
  bool all_grasped = true;
  for (int a = 0; a < num_arms; ++a) {
    const ipc::GraspState g = in.arm[static_cast<std::size_t>(a)]->grasp_state;
    if (g == ipc::GraspState::kClosedEmpty) {
      (void)modes.raise(Event::kFault, in.now_ns, out, "missed grasp: arm %d closed empty at node %u", a,
                        grasp_ids_[static_cast<std::size_t>(a)]);
      return Outcome::kFault;
    }
    if (g != ipc::GraspState::kGrasped) all_grasped = false;
  }
  if (all_grasped) {
    (void)modes.raise(Event::kGrasped, in.now_ns, out, "grasp confirmed at node %u%s", grasp_ids_[0],
                      num_arms > 1 ? " (and the others)" : "");
    return Outcome::kGrasped;
  }
  if (1e-9 * static_cast<double>(in.now_ns - closing_since_ns_) > grasp_timeout_s_) {
    (void)modes.raise(Event::kFault, in.now_ns, out, "grasp not confirmed within %.1f s of closing",
                      grasp_timeout_s_);
    return Outcome::kFault;
  }
  return Outcome::kClosing;
}

}  // namespace softgrasp::loop::detail
