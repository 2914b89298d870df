#include "softgrasp/canopen/cia402_drive.hpp"

#include <limits>

namespace softgrasp::canopen {

namespace {

bool is_fault(DriveState state) noexcept {
  return state == DriveState::kFault || state == DriveState::kFaultReactionActive;
}

const char* stuck_reason(DriveState state) noexcept {
  switch (state) {
    case DriveState::kNotReadyToSwitchOn:
      return "transition timeout: the drive stayed in 'not ready to switch on'";
    case DriveState::kSwitchOnDisabled:
      return "transition timeout: the drive stayed in 'switch on disabled'";
    case DriveState::kReadyToSwitchOn:
      return "transition timeout: the drive stayed in 'ready to switch on'";
    case DriveState::kSwitchedOn:
      return "transition timeout: the drive stayed in 'switched on'";
    case DriveState::kOperationEnabled:
      return "transition timeout: the drive stayed in 'operation enabled'";
    case DriveState::kQuickStopActive:
      return "transition timeout: the drive stayed in 'quick stop active'";
    case DriveState::kFaultReactionActive:
    case DriveState::kFault:
      break;
  }
  return "transition timeout";
}

constexpr const char* kDriveFault = "the drive reports a fault (its EMCY and 0x603F:00 give the error code)";

std::int64_t distance(std::int64_t a, std::int64_t b) noexcept { return a > b ? a - b : b - a; }

}  // namespace

std::string_view to_string(DriveRequest request) noexcept {
  switch (request) {
    case DriveRequest::kDisable:
      return "disable";
    case DriveRequest::kEnable:
      return "enable";
    case DriveRequest::kQuickStop:
      return "quick stop";
    case DriveRequest::kFaultReset:
      return "fault reset";
  }
  return "unknown";
}

Cia402Drive::Cia402Drive(DriveSettings settings) noexcept : settings_(settings) {}

void Cia402Drive::request(DriveRequest request) noexcept {
  if (request == DriveRequest::kFaultReset) {
    reset_attempts_ = 0;
    reset_phase_ = ResetPhase::kLow;
  }
  if (request != request_) restart_timer_ = true;
  request_ = request;
}

std::string_view Cia402Drive::fault_reason() const noexcept {
  return fault_reason_ == nullptr ? std::string_view() : std::string_view(fault_reason_);
}

bool Cia402Drive::at_goal(DriveState state) const noexcept {
  switch (request_) {
    case DriveRequest::kEnable:
      return state == DriveState::kOperationEnabled;
    case DriveRequest::kDisable:
      // Both are "no torque"; a drive not heard from yet shows statusword 0 (not ready).
      return state == DriveState::kSwitchOnDisabled || state == DriveState::kNotReadyToSwitchOn;
    case DriveRequest::kQuickStop:
      return state == DriveState::kQuickStopActive || state == DriveState::kSwitchOnDisabled ||
             state == DriveState::kNotReadyToSwitchOn;
    case DriveRequest::kFaultReset:
      return true;  // timed by the reset attempts
  }
  return true;
}

std::uint16_t Cia402Drive::controlword_for(DriveState state) const noexcept {
  if (is_fault(state)) return cw::kDisableVoltage;
  switch (request_) {
    case DriveRequest::kDisable:
      return cw::kDisableVoltage;
    case DriveRequest::kQuickStop:
      return cw::kQuickStop;
    case DriveRequest::kEnable:
    case DriveRequest::kFaultReset:
      break;
  }
  switch (state) {
    case DriveState::kSwitchOnDisabled:
      return cw::kShutdown;
    case DriveState::kReadyToSwitchOn:
      return cw::kSwitchOn;
    case DriveState::kSwitchedOn:
    case DriveState::kOperationEnabled:
      return cw::kEnableOperation;
    case DriveState::kNotReadyToSwitchOn:
    case DriveState::kQuickStopActive:
    case DriveState::kFaultReactionActive:
    case DriveState::kFault:
      break;
  }
  return cw::kDisableVoltage;
}

std::uint16_t Cia402Drive::fault_reset_step(std::int64_t now_ns, std::uint16_t& events) noexcept {
  if (reset_phase_ == ResetPhase::kLow) {
    if (reset_attempts_ >= settings_.max_fault_reset_attempts) {
      events |= drive_event::kFaultResetFailed;
      request_ = DriveRequest::kDisable;
      return cw::kDisableVoltage;
    }
    reset_phase_ = ResetPhase::kHigh;
    ++reset_attempts_;
    reset_high_since_ns_ = std::numeric_limits<std::int64_t>::max();  // the first high cycle sets it
    return cw::kDisableVoltage;  // bit 7 low, so the next cycle is a rising edge
  }
  if (reset_high_since_ns_ > now_ns) reset_high_since_ns_ = now_ns;
  if (now_ns - reset_high_since_ns_ > settings_.transition_timeout_ns) {
    reset_phase_ = ResetPhase::kLow;
    return fault_reset_step(now_ns, events);
  }
  return cw::kFaultReset;
}

void Cia402Drive::check_following_error(std::uint16_t statusword, std::int32_t actual, std::int64_t now_ns,
                                        std::uint16_t& events) noexcept {
  if (state_ != DriveState::kOperationEnabled) {
    window_exceeded_ = false;
    following_error_active_ = false;
    return;
  }
  const bool exceeded = settings_.following_error_window > 0 &&
                        distance(last_target_, actual) > settings_.following_error_window;
  if (exceeded && !window_exceeded_) window_exceeded_since_ns_ = now_ns;
  window_exceeded_ = exceeded;
  const bool error =
      (statusword & sw::kFollowingError) != 0 ||
      (window_exceeded_ && now_ns - window_exceeded_since_ns_ > settings_.following_error_time_ns);
  if (error && !following_error_active_) events |= drive_event::kFollowingError;
  following_error_active_ = error;
}

DriveCommand Cia402Drive::step(std::uint16_t statusword, std::int32_t position_actual,
                               std::int32_t commanded_target, std::int64_t now_ns) noexcept {
  DriveCommand out;
  const DriveState previous = state_;
  const DriveState current = decode_statusword(statusword);
  const bool changed = first_step_ || current != previous;
  statusword_ = statusword;
  if (changed || restart_timer_) state_since_ns_ = now_ns;
  restart_timer_ = false;
  if (changed) {
    const bool was_fault = !first_step_ && is_fault(previous);
    const bool was_enabled = !first_step_ && previous == DriveState::kOperationEnabled;
    if (is_fault(current) && !was_fault) {
      out.events |= drive_event::kFaultEntered;
      fault_reason_ = kDriveFault;
      if (request_ != DriveRequest::kFaultReset) request_ = DriveRequest::kDisable;
    }
    if (was_fault && !is_fault(current) && request_ == DriveRequest::kFaultReset) {
      out.events |= drive_event::kFaultCleared;
      fault_reason_ = nullptr;
      request_ = DriveRequest::kEnable;
    }
    if (current == DriveState::kOperationEnabled) out.events |= drive_event::kEnabled;
    if (was_enabled) out.events |= drive_event::kDisabled;
    if (current == DriveState::kQuickStopActive) out.events |= drive_event::kQuickStopEntered;
  }
  state_ = current;

  check_following_error(statusword, position_actual, now_ns, out.events);

  if (request_ == DriveRequest::kFaultReset && !is_fault(current)) {
    // Nothing of the drive's to reset: the request clears the master's own
    // latched fault and means "enable".
    fault_reason_ = nullptr;
    request_ = DriveRequest::kEnable;
    state_since_ns_ = now_ns;
  }
  if (request_ == DriveRequest::kFaultReset && current == DriveState::kFault) {
    out.controlword = fault_reset_step(now_ns, out.events);
  } else {
    if (request_ != DriveRequest::kFaultReset && fault_reason_ == nullptr && !is_fault(current) &&
        !at_goal(current) && now_ns - state_since_ns_ > settings_.transition_timeout_ns) {
      out.events |= drive_event::kTransitionTimeout;
      fault_reason_ = stuck_reason(current);
      request_ = DriveRequest::kDisable;
      state_since_ns_ = now_ns;
    }
    out.controlword = controlword_for(current);
  }

  following_ = request_ == DriveRequest::kEnable && current == DriveState::kOperationEnabled && !changed &&
               fault_reason_ == nullptr;
  std::int32_t target = position_actual;
  if (following_) {
    target = commanded_target;
    if (settings_.max_target_step > 0 && distance(target, last_target_) > settings_.max_target_step) {
      target = last_target_;
      out.events |= drive_event::kTargetStepLimited;
    }
  }
  last_target_ = target;
  out.target_position = target;
  first_step_ = false;
  return out;
}

ProfilePositionSetpoint::Output ProfilePositionSetpoint::step(bool following, std::int32_t target,
                                                              std::uint16_t statusword) noexcept {
  const bool acknowledged = (statusword & sw::kOperationModeSpecific12) != 0;
  if (!following) {
    pending_ = false;
    accepted_ = target;
    return {0, target};
  }
  if (pending_) {
    if (!acknowledged)
      return {static_cast<std::uint16_t>(cw::kNewSetPoint | cw::kChangeSetImmediately), handing_};
    pending_ = false;
    accepted_ = handing_;
    return {cw::kChangeSetImmediately, accepted_};
  }
  if (target != accepted_ && !acknowledged) {
    pending_ = true;
    handing_ = target;
    return {static_cast<std::uint16_t>(cw::kNewSetPoint | cw::kChangeSetImmediately), handing_};
  }
  return {cw::kChangeSetImmediately, accepted_};
}

}  // namespace softgrasp::canopen
