#include "softgrasp/kinematics/joint_motion_limiter.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "softgrasp/core/error.hpp"

namespace softgrasp::kinematics {
namespace {

// Relative slack on |v' − v| ≤ a dt when |v| decreases (braking) only.
constexpr double kBrakingSlack = 1e-9;

}  // namespace

std::string_view to_string(LimiterStatus status) noexcept {
  switch (status) {
    case LimiterStatus::kOk:
      return "ok";
    case LimiterStatus::kInvalidInput:
      return "invalid_input";
  }
  return "unknown";
}

double braking_speed(double distance, double acceleration, double dt) noexcept {
  const double unit = acceleration * dt * dt;  // distance of one period at speed a dt
  const double d = distance / unit;
  // The largest m with m(m+1)/2 ≤ d; the sqrt may round either way, so fix m up by one step.
  double m = std::floor((std::sqrt(1.0 + 8.0 * d) - 1.0) / 2.0);
  if (m * (m + 1.0) / 2.0 > d) m -= 1.0;
  if ((m + 1.0) * (m + 2.0) / 2.0 <= d) m += 1.0;
  const double f = std::min((d - m * (m + 1.0) / 2.0) / (m + 1.0), 1.0);
  return (m + f) * acceleration * dt;
}

JointMotionLimiter::JointMotionLimiter(const ArmModel& model) noexcept
    : max_speed_rad_s_(model.max_speed_rad_s()), max_acceleration_rad_s2_(model.max_acceleration_rad_s2()) {}

JointMotionLimiter::JointMotionLimiter(const JointVector& max_speed_rad_s,
                                       const JointVector& max_acceleration_rad_s2)
    : max_speed_rad_s_(max_speed_rad_s), max_acceleration_rad_s2_(max_acceleration_rad_s2) {
  for (int i = 0; i < kNumJoints; ++i) {
    const std::string at = "[" + std::to_string(i) + "]";
    if (!std::isfinite(max_speed_rad_s[i]) || !(max_speed_rad_s[i] > 0.0)) {
      throw core::InputError("joint limiter: max_speed_rad_s" + at + ": expected a finite value > 0 rad/s");
    }
    if (!std::isfinite(max_acceleration_rad_s2[i]) || !(max_acceleration_rad_s2[i] > 0.0)) {
      throw core::InputError("joint limiter: max_acceleration_rad_s2" + at +
                             ": expected a finite value > 0 rad/s^2");
    }
  }
}

LimitedStep JointMotionLimiter::step(const JointSetpoint& previous, const JointVector& target_rad,
                                     double dt_s) const noexcept {
  LimitedStep out;
  out.next = previous;
  if (!previous.position_rad.allFinite() || !previous.velocity_rad_s.allFinite() || !target_rad.allFinite() ||
      !std::isfinite(dt_s) || !(dt_s > 0.0)) {
    out.status = LimiterStatus::kInvalidInput;
    return out;
  }
  for (int i = 0; i < kNumJoints; ++i) {
    const double p = previous.position_rad[i];
    const double v = previous.velocity_rad_s[i];
    const double a = max_acceleration_rad_s2_[i];
    const double delta = target_rad[i] - p;
    const double landing = delta / dt_s;  // the speed that reaches the target in this period
    // The discrete stopping distance from v_max is at most
    // v_max²/(2a) + v_max dt/2 + a dt²/8; beyond that the braking speed
    // exceeds v_max anyway, and the cap keeps braking_speed() finite for any
    // finite target.
    const double vmax = max_speed_rad_s_[i];
    const double reach = vmax * vmax / (2.0 * a) + vmax * dt_s + a * dt_s * dt_s;
    const double brake = braking_speed(std::min(std::abs(delta), reach), a, dt_s);
    // Within one period of braking (|Δ| ≤ a dt²) the braking speed is the
    // landing speed; decided on the distance so that rounding in
    // braking_speed() cannot keep the joint a few ulps short forever.
    const bool lands = std::abs(delta) <= a * dt_s * dt_s && std::abs(landing) <= vmax;
    const double wanted = lands ? landing : std::copysign(std::min(brake, vmax), delta);
    // On the braking curve each speed is exactly the last one less a dt;
    // rounding may ask for a few ulps more, which the braking side allows
    // (else the joint runs ahead of the curve and overshoots).
    const double brake_bound = a * dt_s * (1.0 + kBrakingSlack);
    const double next =
        std::clamp(wanted, v - (v > 0.0 ? brake_bound : a * dt_s), v + (v < 0.0 ? brake_bound : a * dt_s));
    if (lands && next == wanted) {
      out.next.position_rad[i] = target_rad[i];
      out.next.velocity_rad_s[i] = landing;
    } else {
      out.next.position_rad[i] = p + next * dt_s;
      out.next.velocity_rad_s[i] = next;
      out.limited = static_cast<std::uint8_t>(out.limited | (1u << i));
    }
  }
  return out;
}

}  // namespace softgrasp::kinematics
