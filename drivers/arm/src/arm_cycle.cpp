#include "softgrasp/arm/arm_cycle.hpp"

#include <algorithm>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <cstring>

#include "softgrasp/canopen/emcy.hpp"
#include "softgrasp/kinematics/forward_kinematics.hpp"

namespace softgrasp::arm {
namespace {

using canopen::DriveRequest;
namespace drive_event = canopen::drive_event;
namespace node_event = canopen::node_event;

std::array<canopen::NodeConfig, kJointCount + 1> node_configs(const ArmConfig& c) {
  std::array<canopen::NodeConfig, kJointCount + 1> nodes{};
  const auto heartbeat_ns = static_cast<std::int64_t>(std::llround(c.can.heartbeat_period_s * 1e9));
  for (std::size_t i = 0; i < kJointCount; ++i) {
    nodes[i].node = c.drives[i].node_id;
    nodes[i].mode = canopen::OperationMode::kCyclicSynchronousPosition;
    nodes[i].heartbeat_period_ns = heartbeat_ns;
    nodes[i].drive.following_error_window =
        std::llround(c.drives[i].following_error_window_rad * c.drives[i].counts_per_rad);
  }
  // The gripper in CSP too: GripperLogic ramps its target every SYNC. Its
  // squeeze is a following error by design, so the master's window is off
  // (the drive's own 0x6065 is set wide at boot).
  canopen::NodeConfig& g = nodes[kJointCount];
  g.node = c.gripper.node_id;
  g.mode = canopen::OperationMode::kCyclicSynchronousPosition;
  g.heartbeat_period_ns = heartbeat_ns;
  return nodes;
}

std::array<canopen::PositionScale, kJointCount> joint_scales(const ArmConfig& c) {
  const auto scale = [&](std::size_t i) {
    return canopen::PositionScale::from_units_per_radian(c.drives[i].counts_per_rad,
                                                         "joints[].counts_per_rad");
  };
  static_assert(kJointCount == 6);
  return {scale(0), scale(1), scale(2), scale(3), scale(4), scale(5)};
}

/// ArmFault bit for an EMCY's class (the reason text names the code).
std::uint32_t fault_for_emcy(std::uint16_t code, bool gripper) noexcept {
  if (code == canopen::emcy_code::kFollowingError) return ipc::ArmFault::kTrackingError;
  switch (canopen::emcy_category(code)) {
    case canopen::EmcyCategory::kCommunication:
    case canopen::EmcyCategory::kProtocol:
      return ipc::ArmFault::kBusError;
    case canopen::EmcyCategory::kCurrent:
      return gripper ? ipc::ArmFault::kGripperJam : ipc::ArmFault::kOverForce;
    default:
      return ipc::ArmFault::kInternal;
  }
}

}  // namespace

ArmCycle::ArmCycle(const ArmConfig& config, std::int64_t now_ns)
    : config_(config),
      model_(config.kinematics, config.source_file + ": joints"),
      ik_(model_),
      limiter_(model_),
      master_(node_configs(config), now_ns, config.can.heartbeat_timeout_s / config.can.heartbeat_period_s),
      scales_(joint_scales(config)),
      gate_(config),
      gripper_(config.gripper),
      dt_s_(config.can.sync_period_s),
      phase_since_ns_(now_ns) {
  master_.request_all(DriveRequest::kEnable);
  set_reason("enabling the drives");
}

void ArmCycle::set_reason(const char* format, ...) noexcept {
  va_list args;
  va_start(args, format);
  std::vsnprintf(reason_.data(), reason_.size(), format, args);
  va_end(args);
}

void ArmCycle::fault(std::uint32_t bits, std::int64_t now_ns, const char* format, ...) noexcept {
  fault_bits_ |= bits;
  if (state_ == ipc::DriverState::kFault) return;  // the first reason stays
  va_list args;
  va_start(args, format);
  std::vsnprintf(reason_.data(), reason_.size(), format, args);
  va_end(args);
  state_ = ipc::DriverState::kFault;
  // Every drive still enabled stops now; a faulted one is in its own
  // reaction. A shutdown in progress goes on (it ends in disable anyway).
  if (phase_ == Phase::kStoppingForShutdown || phase_ == Phase::kDisabling) return;
  phase_ = Phase::kRunning;
  phase_since_ns_ = now_ns;
  master_.request_all(DriveRequest::kQuickStop);
}

void ArmCycle::measure() noexcept {
  for (std::size_t i = 0; i < kJointCount; ++i) {
    measured_rad_[static_cast<Eigen::Index>(i)] =
        scales_[i].to_radians(master_.status(i).feedback.position_actual);
  }
  measured_opening_m_ = static_cast<double>(master_.status(kGripperIndex).feedback.position_actual) /
                        config_.gripper.counts_per_m;
}

void ArmCycle::start_running(std::int64_t now_ns) noexcept {
  // The set-points start at the measured positions: enabling moves nothing.
  setpoint_.position_rad = measured_rad_;
  setpoint_.velocity_rad_s.setZero();
  joint_target_ = measured_rad_;
  target_pose_ = kinematics::forward(model_, measured_rad_);
  gripper_.reset(measured_opening_m_);
  gripper_target_m_ = measured_opening_m_;
  phase_ = Phase::kRunning;
  phase_since_ns_ = now_ns;
}

void ArmCycle::read_events(std::int64_t now_ns) noexcept {
  for (std::size_t i = 0; i < master_.size(); ++i) {
    const canopen::NodeEvents ev = master_.take_events(i);
    const canopen::NodeStatus& st = master_.status(i);
    const bool gripper = i == kGripperIndex;
    const char* what = gripper ? "gripper" : "joint";
    const int index = gripper ? 0 : static_cast<int>(i);
    if ((ev.node & node_event::kEmcy) != 0) {
      fault(fault_for_emcy(st.last_emcy.error_code, gripper), now_ns, "%s %d (node %u): EMCY 0x%04X %.*s",
            what, index, st.node, st.last_emcy.error_code,
            static_cast<int>(canopen::describe_emcy(st.last_emcy.error_code).size()),
            canopen::describe_emcy(st.last_emcy.error_code).data());
    }
    if ((ev.node & node_event::kHeartbeatLost) != 0)
      fault(ipc::ArmFault::kBusError, now_ns, "%s %d (node %u): heartbeat lost", what, index, st.node);
    if ((ev.node & node_event::kReset) != 0)
      fault(ipc::ArmFault::kBusError, now_ns, "%s %d (node %u): the node reset itself", what, index, st.node);
    if ((ev.drive & drive_event::kFollowingError) != 0 && !gripper)
      fault(ipc::ArmFault::kTrackingError, now_ns, "joint %d (node %u): following error", index, st.node);
    if ((ev.drive & drive_event::kTransitionTimeout) != 0)
      fault(ipc::ArmFault::kInternal, now_ns, "%s %d (node %u): the drive did not follow its state machine",
            what, index, st.node);
    if ((ev.drive & drive_event::kFaultEntered) != 0)
      fault(gripper ? ipc::ArmFault::kGripperJam : ipc::ArmFault::kInternal, now_ns,
            "%s %d (node %u): drive fault", what, index, st.node);
  }
}

void ArmCycle::apply_commands(const CycleInputs& in) noexcept {
  bool have_move = false;
  Eigen::Isometry3d move_target = target_pose_;
  for (const ipc::GripperCommand& command : in.commands) {
    const GateDecision d =
        gate_.accept(command, in.command_generation, have_move ? move_target : target_pose_, in.now_ns);
    switch (d.verdict) {
      case GateVerdict::kRepeat:
      case GateVerdict::kStale:
        continue;
      case GateVerdict::kRejected:
        fault_bits_ |= d.fault_bits;
        set_reason("command %llu refused: %s", static_cast<unsigned long long>(command.sequence),
                   (d.fault_bits & ipc::ArmFault::kWorkspaceLimit) != 0 ? "target outside the workspace box"
                                                                        : "invalid pose or mode");
        continue;
      default:
        break;
    }
    if (state_ == ipc::DriverState::kFault) {
      // Refused until cleared; a hold asks for the fault reset.
      if (d.verdict == GateVerdict::kHold && phase_ != Phase::kResetting) {
        master_.request_all(DriveRequest::kFaultReset);
        phase_ = Phase::kResetting;
        phase_since_ns_ = in.now_ns;
      }
      continue;
    }
    fault_bits_ &=
        ~(ipc::ArmFault::kCommandRejected | ipc::ArmFault::kWorkspaceLimit | ipc::ArmFault::kJointLimit);
    if (d.verdict == GateVerdict::kQuickStop) {
      master_.request_all(DriveRequest::kQuickStop);
      state_ = ipc::DriverState::kQuickStopped;
      phase_ = Phase::kQuickStopping;
      have_move = false;
      set_reason("quick stop (command %llu)", static_cast<unsigned long long>(command.sequence));
      continue;
    }
    if (state_ == ipc::DriverState::kQuickStopped) {
      // A hold or move resumes: enable again; set-points restart where the arm stopped.
      fault_bits_ &= ~ipc::ArmFault::kCommandTimeout;
      master_.request_all(DriveRequest::kEnable);
      phase_ = Phase::kEnabling;
      state_ = ipc::DriverState::kHolding;
      set_reason("resuming after a quick stop");
    }
    gripper_.request(d.gripper, in.now_ns);
    if (d.verdict == GateVerdict::kHold) {
      joint_target_ = setpoint_.position_rad;
      target_pose_ = kinematics::forward(model_, setpoint_.position_rad);
      have_move = false;
      state_ = ipc::DriverState::kHolding;
    } else {  // kMove
      have_move = true;
      move_target = d.target;
    }
  }
  if (!have_move || state_ == ipc::DriverState::kFault) return;
  // One IK per cycle: the newest move; seeded by the last joint target (a
  // per-cycle move is small, so it converges in a few iterations).
  const Eigen::Quaterniond q(move_target.linear());
  const kinematics::IkResult r = ik_.solve(move_target.translation(), q, joint_target_);
  if (r.status == kinematics::IkStatus::kConverged) {
    joint_target_ = r.joints;
    target_pose_ = move_target;
    state_ = ipc::DriverState::kMoving;
    set_reason("moving");
  } else if (r.status == kinematics::IkStatus::kJointLimit) {
    fault_bits_ |= ipc::ArmFault::kCommandRejected | ipc::ArmFault::kJointLimit;
    set_reason("move refused: joint %d would leave its limits", r.joint);
  } else {
    fault_bits_ |= ipc::ArmFault::kCommandRejected;
    set_reason("move refused: no joint solution reaches the pose (%s, %.3g mm off)",
               kinematics::to_string(r.status).data(), r.position_error_m * 1e3);
  }
}

void ArmCycle::begin_shutdown() noexcept {
  if (phase_ == Phase::kStoppingForShutdown || phase_ == Phase::kDisabling) return;
  master_.request_all(DriveRequest::kQuickStop);
  phase_ = Phase::kStoppingForShutdown;
  phase_since_ns_ = -1;  // the next step's time (begin_shutdown has no clock)
  state_ = ipc::DriverState::kQuickStopped;
  set_reason("shutting down: quick stop, then disable");
}

void ArmCycle::step(const CycleInputs& in, CycleOutputs& out) noexcept {
  for (const can::CanFrame& frame : in.frames) master_.process(frame);
  measure();
  if (in.bus_state == can::BusState::kBusOff) fault(ipc::ArmFault::kBusError, in.now_ns, "CAN bus-off");
  read_events(in.now_ns);

  const double since_s = static_cast<double>(in.now_ns - phase_since_ns_) * 1e-9;
  switch (phase_) {
    case Phase::kEnabling:
      if (master_.all_following()) {
        start_running(in.now_ns);
        if (state_ == ipc::DriverState::kInitialising) {
          state_ = ipc::DriverState::kReady;
          set_reason("every drive in Operation enabled");
        }
      } else if (since_s > config_.can.boot_timeout_s) {
        fault(ipc::ArmFault::kInternal, in.now_ns, "the drives did not reach Operation enabled within %.3g s",
              config_.can.boot_timeout_s);
      }
      break;
    case Phase::kResetting:
      if (master_.all_following()) {
        fault_bits_ = 0;
        state_ = ipc::DriverState::kHolding;
        start_running(in.now_ns);
        set_reason("fault cleared: holding");
      }
      break;
    case Phase::kStoppingForShutdown: {
      if (phase_since_ns_ < 0) phase_since_ns_ = in.now_ns;
      // Disable once every drive has come to rest in its quick stop (or after
      // 0.5 s: a drive that does not report rest is disabled anyway).
      bool at_rest = true;
      for (std::size_t i = 0; i < master_.size(); ++i)
        at_rest = at_rest && master_.status(i).feedback.velocity_actual == 0;
      const double stopping_s = static_cast<double>(in.now_ns - phase_since_ns_) * 1e-9;
      if (stopping_s > 0.5 || (at_rest && stopping_s > 0.0)) {
        master_.request_all(DriveRequest::kDisable);
        phase_ = Phase::kDisabling;
        phase_since_ns_ = in.now_ns;
      }
      break;
    }
    case Phase::kDisabling: {
      bool all_disabled = true;
      for (std::size_t i = 0; i < master_.size(); ++i) {
        const canopen::DriveState s = canopen::decode_statusword(master_.status(i).feedback.statusword);
        all_disabled = all_disabled && s != canopen::DriveState::kOperationEnabled &&
                       s != canopen::DriveState::kQuickStopActive;
      }
      if (all_disabled || since_s > 1.0) shutdown_done_ = true;
      break;
    }
    default:
      break;
  }

  const bool accepting = phase_ == Phase::kRunning || phase_ == Phase::kQuickStopping ||
                         phase_ == Phase::kEnabling || phase_ == Phase::kResetting;
  if (accepting && state_ != ipc::DriverState::kInitialising) apply_commands(in);

  if (phase_ == Phase::kRunning &&
      (state_ == ipc::DriverState::kMoving || state_ == ipc::DriverState::kHolding) &&
      gate_.timed_out(in.now_ns)) {
    master_.request_all(DriveRequest::kQuickStop);
    state_ = ipc::DriverState::kQuickStopped;
    phase_ = Phase::kQuickStopping;
    fault_bits_ |= ipc::ArmFault::kCommandTimeout;
    set_reason("quick stop: no command for %.3g s", config_.command_timeout_s);
  }

  // Set-points: only while the drives follow (else the master sends the actual position).
  std::span<const std::int32_t> targets;
  if (phase_ == Phase::kRunning && state_ != ipc::DriverState::kFault &&
      state_ != ipc::DriverState::kQuickStopped) {
    const kinematics::LimitedStep s = limiter_.step(setpoint_, joint_target_, dt_s_);
    setpoint_ = s.next;
    for (std::size_t i = 0; i < kJointCount; ++i) {
      const double error = std::abs(setpoint_.position_rad[static_cast<Eigen::Index>(i)] -
                                    measured_rad_[static_cast<Eigen::Index>(i)]);
      if (error > config_.drives[i].following_error_window_rad) {
        fault(ipc::ArmFault::kTrackingError, in.now_ns,
              "joint %zu: %.4f rad behind its set-point (window %.4f)", i, error,
              config_.drives[i].following_error_window_rad);
      }
      targets_[i] = scales_[i].to_units(setpoint_.position_rad[static_cast<Eigen::Index>(i)]);
    }
    const GripperStep g = gripper_.step(measured_opening_m_, dt_s_, in.now_ns);
    if (g.jammed) fault(ipc::ArmFault::kGripperJam, in.now_ns, "gripper jammed: the jaws did not move");
    gripper_target_m_ = g.target_m;
    targets_[kGripperIndex] =
        static_cast<std::int32_t>(std::llround(g.target_m * config_.gripper.counts_per_m));
    if (state_ != ipc::DriverState::kFault) targets = targets_;
  } else if (phase_ == Phase::kQuickStopping) {
    // The drives decelerate on their own (quick stop active); the set-points follow the measurement.
    setpoint_.position_rad = measured_rad_;
    setpoint_.velocity_rad_s.setZero();
    joint_target_ = measured_rad_;
  }
  out.frames = master_.write_cycle(targets, in.now_ns);

  // The state the daemon sees.
  ipc::ArmState& s = out.state;
  s.time_ns = in.now_ns;
  s.last_command_sequence = gate_.last_sequence();
  const Eigen::Isometry3d pose = kinematics::forward(model_, measured_rad_);
  s.gripper_position_m = {pose.translation().x(), pose.translation().y(), pose.translation().z()};
  const Eigen::Quaterniond q(pose.linear());
  s.gripper_orientation = {q.w(), q.x(), q.y(), q.z()};
  s.gripper_opening_m = measured_opening_m_;
  s.fault_bits = fault_bits_;
  s.grasp_state = gripper_.state();
  s.driver_state = state_;
  out.reason = std::string_view(reason_.data());
  out.state_changed = state_ != last_state_ || std::strcmp(reason_.data(), last_reason_.data()) != 0;
  last_state_ = state_;
  last_reason_ = reason_;
}

}  // namespace softgrasp::arm
