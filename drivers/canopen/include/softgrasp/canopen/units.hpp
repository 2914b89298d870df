#pragma once
// Position units: the drive's position objects (0x607A target, 0x6064
// actual, 0x606C velocity per second) are in its "position units"; the arm
// driver works in radians. The scale comes from the config (counts per
// radian) or from the drive's factor group (CiA 402 §6.5):
//   0x608F position encoder resolution = encoder increments / motor revolutions
//   0x6091 gear ratio                  = motor revolutions / shaft revolutions
//   0x6092 feed constant               = feed / shaft revolutions
// CiA 402 defines the position unit through the feed constant: one shaft
// (joint) revolution is `feed / shaft revolutions` position units; encoder
// resolution and gear ratio convert position units to the drive's internal
// increments (increments_per_radian, for diagnostics). So
//   position units per radian = (feed / feed shaft revolutions) / 2π.
//
// Real-time contract: the conversions never allocate or throw (they
// saturate at the int32 range); the constructors and read_factor_group are
// setup and throw.

#include <cstdint>

namespace softgrasp::canopen {

class SdoSession;

struct FactorGroup {
  std::uint32_t encoder_increments = 0;      ///< 0x608F:01
  std::uint32_t motor_revolutions = 0;       ///< 0x608F:02
  std::uint32_t gear_motor_revolutions = 0;  ///< 0x6091:01
  std::uint32_t gear_shaft_revolutions = 0;  ///< 0x6091:02
  std::uint32_t feed = 0;                    ///< 0x6092:01
  std::uint32_t feed_shaft_revolutions = 0;  ///< 0x6092:02
};

/// Reads the three objects (six SDO uploads).
[[nodiscard]] FactorGroup read_factor_group(SdoSession& session);

/// Internal encoder increments per radian of the joint (0x608F × 0x6091 / 2π).
[[nodiscard]] double increments_per_radian(const FactorGroup& group) noexcept;

class PositionScale {
 public:
  /// Throws core::InputError unless `units_per_radian` is finite and > 0;
  /// `what` names the source in the message (a config field).
  static PositionScale from_units_per_radian(double units_per_radian, const char* what);
  /// Throws core::InputError naming the node if the feed constant has a zero.
  static PositionScale from_factor_group(const FactorGroup& group, int node);

  [[nodiscard]] double units_per_radian() const noexcept { return units_per_radian_; }
  /// Radians → position units, rounded to nearest, saturated to int32.
  [[nodiscard]] std::int32_t to_units(double radians) const noexcept;
  [[nodiscard]] double to_radians(std::int32_t units) const noexcept;
  /// Position units per second → rad/s.
  [[nodiscard]] double velocity_to_si(std::int32_t units_per_second) const noexcept;

 private:
  explicit PositionScale(double units_per_radian) noexcept : units_per_radian_(units_per_radian) {}
  double units_per_radian_;
};

}  // namespace softgrasp::canopen
