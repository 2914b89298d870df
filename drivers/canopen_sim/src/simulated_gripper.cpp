#include "softgrasp/canopen_sim/simulated_gripper.hpp"

#include <limits>

#include "softgrasp/core/error.hpp"

namespace softgrasp::canopen_sim {
namespace {

DriveConfig with_stops(const GripperConfig& config) {
  if (!(config.max_opening > 0.0)) {
    throw core::InputError("simulated gripper config: max_opening: expected > 0 m");
  }
  DriveConfig drive = config.drive;
  drive.lower_stop = 0.0;
  drive.upper_stop = config.max_opening;
  return drive;
}

}  // namespace

SimulatedGripper::SimulatedGripper(const GripperConfig& config) : SimulatedDrive(with_stops(config)) {
  if (config.object_width) {
    if (!(*config.object_width >= 0.0 && *config.object_width <= config.max_opening)) {
      throw core::InputError("simulated gripper config: object_width: expected 0 .. max_opening m");
    }
    place_object(*config.object_width);
  }
}

void SimulatedGripper::place_object(double width) noexcept { set_lower_obstacle(width * counts_per_unit()); }

void SimulatedGripper::remove_object() noexcept {
  set_lower_obstacle(std::numeric_limits<double>::quiet_NaN());
}

double SimulatedGripper::opening() const noexcept { return snapshot().motor_position / counts_per_unit(); }

}  // namespace softgrasp::canopen_sim
