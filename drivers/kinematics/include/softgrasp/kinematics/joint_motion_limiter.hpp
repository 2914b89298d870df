#pragma once
// The joint-space safety gate between the IK and the drives (as
// ros2_control's joint_limits: its own small class the cycle calls): from
// the previous setpoint (position, velocity) and a target position, the next
// setpoint one period dt later that keeps every joint within its speed and
// acceleration limits and stops at the target without overshoot.
//
// Per joint, in discrete time (the drive holds the velocity v' over the
// period, p' = p + v' dt, and |v' − v| ≤ a dt):
//   v' = clamp(sign(Δ) · min(v_brake(|Δ|), v_max),  v − a dt,  v + a dt),
// Δ = target − p. v_brake(D) is the largest speed from which the joint can
// still stop exactly at the target decelerating by at most a dt per period:
// with D = m(m+1)/2 · a dt² + f (m+1) · a dt² (m integer, 0 ≤ f < 1),
// v_brake = (m + f) a dt — the discrete form of the braking distance
// v²/(2a). Below one step of braking (m = 0) this is Δ/dt: the joint lands
// on the target, whose value is then copied exactly.
//
// When a joint moves too fast to stop in time (the target jumped back
// towards it), it brakes at a and overshoots; that is the only overshoot
// beyond rounding (p + v' dt may pass the target by an ulp, and the next
// period's landing takes it back exactly). A braking step may exceed a dt
// by 1e-9 relative, so that rounding never pushes a joint off the braking
// curve.
// If a previous speed exceeds v_max (limits lowered), it comes down by a dt
// per period: the acceleration limit is never broken.
//
// Real-time contract: step() never allocates and never throws.

#include <cstdint>
#include <string_view>

#include "softgrasp/kinematics/arm_model.hpp"

namespace softgrasp::kinematics {

struct JointSetpoint {
  JointVector position_rad = JointVector::Zero();  ///< [rad]
  JointVector velocity_rad_s =
      JointVector::Zero();  ///< held over the period that ends at position_rad [rad/s]
};

enum class LimiterStatus : std::uint8_t {
  kOk,
  kInvalidInput,  ///< non-finite setpoint or target, or dt not finite and > 0: `next` = previous
};

[[nodiscard]] std::string_view to_string(LimiterStatus status) noexcept;

struct LimitedStep {
  LimiterStatus status = LimiterStatus::kOk;
  JointSetpoint next;
  /// Bit i set: joint i did not reach its target this period (its speed,
  /// acceleration or braking limit shaped the step).
  std::uint8_t limited = 0;

  [[nodiscard]] bool joint_limited(int i) const noexcept { return (limited >> i) & 1u; }
};

class JointMotionLimiter {
 public:
  /// Takes the speed and acceleration limits of `model`.
  explicit JointMotionLimiter(const ArmModel& model) noexcept;
  /// Limits given directly [rad/s], [rad/s²]; throws core::InputError unless every entry is finite and > 0.
  JointMotionLimiter(const JointVector& max_speed_rad_s, const JointVector& max_acceleration_rad_s2);

  /// The setpoint `dt_s` [s] after `previous`, towards `target_rad`. Allocation-free.
  [[nodiscard]] LimitedStep step(const JointSetpoint& previous, const JointVector& target_rad,
                                 double dt_s) const noexcept;

  [[nodiscard]] const JointVector& max_speed_rad_s() const noexcept { return max_speed_rad_s_; }
  [[nodiscard]] const JointVector& max_acceleration_rad_s2() const noexcept {
    return max_acceleration_rad_s2_;
  }

 private:
  JointVector max_speed_rad_s_;
  JointVector max_acceleration_rad_s2_;
};

/// v_brake (joint_motion_limiter.hpp) for a remaining distance `distance`
/// ≥ 0 [rad], acceleration `acceleration` > 0 [rad/s²] and period `dt` > 0 [s].
[[nodiscard]] double braking_speed(double distance, double acceleration, double dt) noexcept;

}  // namespace softgrasp::kinematics
