#include "softgrasp/arm/command_gate.hpp"

#include <cmath>

namespace softgrasp::arm {
namespace {

bool finite(const ipc::Vec3& v) noexcept {
  return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

/// The command's quaternion, if it is a unit one (the daemon rounds nothing
/// on the way, so 1e-6 is generous for doubles copied from a measurement).
bool unit_quaternion(const ipc::Quaternion& q, Eigen::Quaterniond& out) noexcept {
  if (!std::isfinite(q.w) || !std::isfinite(q.x) || !std::isfinite(q.y) || !std::isfinite(q.z)) return false;
  out = Eigen::Quaterniond(q.w, q.x, q.y, q.z);
  if (std::abs(out.norm() - 1.0) > 1e-6) return false;
  out.normalize();
  return true;
}

}  // namespace

CommandGate::CommandGate(const ArmConfig& config) noexcept
    : workspace_min_(config.workspace_min_m[0], config.workspace_min_m[1], config.workspace_min_m[2]),
      workspace_max_(config.workspace_max_m[0], config.workspace_max_m[1], config.workspace_max_m[2]),
      timeout_ns_(static_cast<std::int64_t>(std::llround(config.command_timeout_s * 1e9))) {}

GateDecision CommandGate::accept(const ipc::GripperCommand& command, std::uint64_t generation,
                                 const Eigen::Isometry3d& current_target, std::int64_t now_ns) noexcept {
  GateDecision d;
  if (generation != generation_) {
    generation_ = generation;
    last_sequence_ = 0;
  }
  if (command.sequence <= last_sequence_) {
    d.verdict = GateVerdict::kRepeat;
    return d;
  }
  if (now_ns - command.time_ns > timeout_ns_) {
    d.verdict = GateVerdict::kStale;
    return d;
  }
  last_sequence_ = command.sequence;
  last_fresh_ns_ = now_ns;
  seen_any_ = true;
  d.gripper = command.gripper;
  switch (command.mode) {
    case ipc::CommandMode::kHold:
      d.verdict = GateVerdict::kHold;
      return d;
    case ipc::CommandMode::kQuickStop:
      d.verdict = GateVerdict::kQuickStop;
      return d;
    case ipc::CommandMode::kMove:
      break;
    default:
      d.verdict = GateVerdict::kRejected;
      d.fault_bits = ipc::ArmFault::kCommandRejected;
      return d;
  }
  Eigen::Quaterniond q;
  if (!finite(command.position_m) || !unit_quaternion(command.orientation, q) ||
      (command.reference != ipc::PoseReference::kAbsolute &&
       command.reference != ipc::PoseReference::kIncrement)) {
    d.verdict = GateVerdict::kRejected;
    d.fault_bits = ipc::ArmFault::kCommandRejected;
    return d;
  }
  const Eigen::Vector3d p(command.position_m.x, command.position_m.y, command.position_m.z);
  Eigen::Isometry3d target = Eigen::Isometry3d::Identity();
  if (command.reference == ipc::PoseReference::kAbsolute) {
    target.linear() = q.toRotationMatrix();
    target.translation() = p;
  } else {
    target.linear() = q.toRotationMatrix() * current_target.linear();
    target.translation() = current_target.translation() + p;
  }
  const Eigen::Vector3d t = target.translation();
  if ((t.array() < workspace_min_.array()).any() || (t.array() > workspace_max_.array()).any()) {
    d.verdict = GateVerdict::kRejected;
    d.fault_bits = ipc::ArmFault::kCommandRejected | ipc::ArmFault::kWorkspaceLimit;
    return d;
  }
  d.verdict = GateVerdict::kMove;
  d.target = target;
  return d;
}

bool CommandGate::timed_out(std::int64_t now_ns) const noexcept {
  return seen_any_ && now_ns - last_fresh_ns_ > timeout_ns_;
}

}  // namespace softgrasp::arm
