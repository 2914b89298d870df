#include "motion.hpp"

#include <algorithm>
#include <cmath>

namespace softgrasp::canopen_sim {

void Motor::follow(double reference, double reference_velocity, double dt, const MotorLimits& limits,
                   const MotorStops& stops) noexcept {
  if (dt <= 0.0) return;
  const double error = reference - position_;
  const double magnitude = std::abs(error);
  // The lag's exact velocity over one step (stable for dt > lag).
  const double lag_speed = limits.lag > 0.0 ? magnitude * -std::expm1(-dt / limits.lag) / dt : magnitude / dt;
  const double closing_cap = std::sqrt(2.0 * limits.max_acceleration * magnitude);
  const double feed = std::clamp(reference_velocity, -limits.max_velocity, limits.max_velocity);
  double wanted = std::copysign(lag_speed, error);
  wanted = error >= 0.0 ? std::min(wanted, feed + closing_cap) : std::max(wanted, feed - closing_cap);
  wanted = std::clamp(wanted, -limits.max_velocity, limits.max_velocity);
  const double dv_max = limits.max_acceleration * dt;
  velocity_ += std::clamp(wanted - velocity_, -dv_max, dv_max);
  move(dt, reference, stops);
}

bool Motor::brake(double deceleration, double dt, const MotorStops& stops) noexcept {
  const double dv = deceleration * dt;
  velocity_ = std::abs(velocity_) <= dv ? 0.0 : velocity_ - std::copysign(dv, velocity_);
  move(dt, position_ + velocity_, stops);
  return velocity_ == 0.0;
}

void Motor::move(double dt, double reference, const MotorStops& stops) noexcept {
  constexpr double kHalfCount = 0.5;
  if (stops.blocked) {
    velocity_ = 0.0;
    pressing_ = std::abs(reference - position_) > kHalfCount;
    return;
  }
  double next = position_ + velocity_ * dt;
  pressing_ = false;
  if (next <= stops.lower) {
    next = std::max(stops.lower, std::min(position_, next));  // an obstacle placed inside: stay put
    velocity_ = 0.0;
    pressing_ = reference < next - kHalfCount;
  } else if (next >= stops.upper) {
    next = std::min(stops.upper, std::max(position_, next));
    velocity_ = 0.0;
    pressing_ = reference > next + kHalfCount;
  }
  position_ = next;
}

void ProfileGenerator::step(double dt, double velocity, double acceleration, bool halt) noexcept {
  if (!active_ || dt <= 0.0) return;
  if (velocity <= 0.0 || acceleration <= 0.0) return;  // a zero profile holds the demand
  const double remaining = target_ - position_;
  const double wanted =
      halt
          ? 0.0
          : std::copysign(std::min(velocity, std::sqrt(2.0 * acceleration * std::abs(remaining))), remaining);
  const double dv_max = acceleration * dt;
  velocity_ += std::clamp(wanted - velocity_, -dv_max, dv_max);
  const double step = velocity_ * dt;
  // Arriving (or passing it within this step) ends the move on the target.
  if (std::abs(remaining) <= 1e-9 ||
      (std::signbit(step) == std::signbit(remaining) && std::abs(step) >= std::abs(remaining))) {
    position_ = target_;
    velocity_ = 0.0;
    active_ = false;
    return;
  }
  position_ += step;
}

}  // namespace softgrasp::canopen_sim
