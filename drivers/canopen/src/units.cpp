#include "softgrasp/canopen/units.hpp"

#include <cmath>
#include <limits>
#include <numbers>
#include <string>

#include "softgrasp/canopen/sdo_session.hpp"
#include "softgrasp/core/error.hpp"

namespace softgrasp::canopen {

FactorGroup read_factor_group(SdoSession& session) {
  FactorGroup group;
  group.encoder_increments = session.read_u32(od::kPositionEncoderResolution, 1);
  group.motor_revolutions = session.read_u32(od::kPositionEncoderResolution, 2);
  group.gear_motor_revolutions = session.read_u32(od::kGearRatio, 1);
  group.gear_shaft_revolutions = session.read_u32(od::kGearRatio, 2);
  group.feed = session.read_u32(od::kFeedConstant, 1);
  group.feed_shaft_revolutions = session.read_u32(od::kFeedConstant, 2);
  return group;
}

double increments_per_radian(const FactorGroup& group) noexcept {
  if (group.motor_revolutions == 0 || group.gear_shaft_revolutions == 0) return 0.0;
  const double per_motor_rev = static_cast<double>(group.encoder_increments) / group.motor_revolutions;
  const double motor_per_shaft =
      static_cast<double>(group.gear_motor_revolutions) / group.gear_shaft_revolutions;
  return per_motor_rev * motor_per_shaft / (2.0 * std::numbers::pi);
}

PositionScale PositionScale::from_units_per_radian(double units_per_radian, const char* what) {
  if (!std::isfinite(units_per_radian) || units_per_radian <= 0.0) {
    throw core::InputError(std::string(what) +
                           ": expected a finite position-units-per-radian factor > 0, got " +
                           std::to_string(units_per_radian));
  }
  return PositionScale(units_per_radian);
}

PositionScale PositionScale::from_factor_group(const FactorGroup& group, int node) {
  if (group.feed == 0 || group.feed_shaft_revolutions == 0) {
    throw core::InputError("CANopen node " + std::to_string(node) + ": feed constant 0x6092 = " +
                           std::to_string(group.feed) + " / " + std::to_string(group.feed_shaft_revolutions) +
                           ": expected two non-zero values (position units per shaft revolution)");
  }
  return PositionScale(static_cast<double>(group.feed) / group.feed_shaft_revolutions /
                       (2.0 * std::numbers::pi));
}

std::int32_t PositionScale::to_units(double radians) const noexcept {
  const double units = std::round(radians * units_per_radian_);
  constexpr double kMax = std::numeric_limits<std::int32_t>::max();
  constexpr double kMin = std::numeric_limits<std::int32_t>::min();
  if (!(units < kMax)) return std::numeric_limits<std::int32_t>::max();  // NaN saturates high too
  if (units < kMin) return std::numeric_limits<std::int32_t>::min();
  return static_cast<std::int32_t>(units);
}

double PositionScale::to_radians(std::int32_t units) const noexcept { return units / units_per_radian_; }

double PositionScale::velocity_to_si(std::int32_t units_per_second) const noexcept {
  return units_per_second / units_per_radian_;
}

}  // namespace softgrasp::canopen
