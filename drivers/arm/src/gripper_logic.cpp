#include "softgrasp/arm/gripper_logic.hpp"

#include <algorithm>
#include <cmath>

namespace softgrasp::arm {

GripperLogic::GripperLogic(const GripperSettings& settings) noexcept : s_(settings) {}

void GripperLogic::reset(double opening_m) noexcept {
  target_m_ = opening_m;
  start_m_ = opening_m;
  previous_m_ = opening_m;
  goal_m_ = -1.0;
  jammed_ = false;
  moved_ = true;
  state_ = opening_m >= s_.open_m - s_.grasp_detection_m     ? ipc::GraspState::kOpen
           : opening_m <= s_.closed_m + s_.grasp_detection_m ? ipc::GraspState::kClosedEmpty
                                                             : ipc::GraspState::kUnknown;
}

void GripperLogic::request(ipc::GripperAction action, std::int64_t now_ns) noexcept {
  if (action == ipc::GripperAction::kClose) {
    if (state_ == ipc::GraspState::kClosing || state_ == ipc::GraspState::kGrasped ||
        state_ == ipc::GraspState::kClosedEmpty)
      return;
    state_ = ipc::GraspState::kClosing;
    goal_m_ = s_.closed_m;
  } else if (action == ipc::GripperAction::kOpen) {
    if (state_ == ipc::GraspState::kOpening || state_ == ipc::GraspState::kOpen) return;
    state_ = ipc::GraspState::kOpening;
    goal_m_ = s_.open_m;
  } else {
    return;
  }
  start_m_ = target_m_;
  started_ns_ = now_ns;
  moved_ = false;
  jammed_ = false;
}

GripperStep GripperLogic::step(double measured_m, double dt_s, std::int64_t now_ns) noexcept {
  const double max_step = s_.speed_m_s * dt_s;
  // Stopped: moved less than a tenth of what the ramp asks per cycle (a
  // drive that merely lags its ramp still moves at about the ramp's speed).
  const bool stopped = std::abs(measured_m - previous_m_) < 0.1 * max_step;
  previous_m_ = measured_m;
  if (!moved_ && std::abs(measured_m - start_m_) > s_.grasp_detection_m) moved_ = true;
  const bool moving_request = state_ == ipc::GraspState::kClosing || state_ == ipc::GraspState::kOpening;
  if (moving_request && !moved_ && static_cast<double>(now_ns - started_ns_) > s_.jam_timeout_s * 1e9) {
    jammed_ = true;
    target_m_ = measured_m;  // stop pushing a jammed mechanism
  }
  if (!jammed_ && state_ != ipc::GraspState::kGrasped && goal_m_ >= 0.0) {
    // Ramp towards the end the request asked for (also after the state
    // says kOpen: the last grasp_detection_m is still travelled).
    target_m_ = goal_m_ < target_m_ ? std::max(goal_m_, target_m_ - max_step)
                                    : std::min(goal_m_, target_m_ + max_step);
  }
  if (!jammed_) {
    if (state_ == ipc::GraspState::kClosing) {
      if (measured_m <= s_.closed_m + s_.grasp_detection_m) {
        state_ = ipc::GraspState::kClosedEmpty;
      } else if (moved_ && stopped && measured_m - target_m_ > s_.blocked_following_error_m) {
        // Stopped short with the drive pushing: held by what is between the jaws.
        state_ = ipc::GraspState::kGrasped;
        target_m_ = measured_m - s_.blocked_following_error_m;
      }
    } else if (state_ == ipc::GraspState::kOpening && measured_m >= s_.open_m - s_.grasp_detection_m) {
      state_ = ipc::GraspState::kOpen;
    }
  }
  return GripperStep{target_m_, state_, jammed_};
}

}  // namespace softgrasp::arm
