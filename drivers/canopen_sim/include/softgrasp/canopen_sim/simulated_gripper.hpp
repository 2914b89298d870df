#pragma once
// A simulated gripper: a CiA 402 drive whose position is the jaw opening
// (0 = jaws closed, counts per metre), in profile position or cyclic
// synchronous position. An object placed between the jaws is a stop the
// jaws cannot close past: closing on it stops at its width, the current
// actual value (0x6078) goes to the contact current and the following
// error grows while the target is further closed — what the master's grasp
// detection looks at. Closed on nothing, the jaws reach the closed end (0).
// A jam blocks the motor at whatever opening it has.
//
// Same real-time and threading contract as SimulatedDrive: place_object,
// remove_object and set_jammed are safe from any thread.

#include <optional>

#include "softgrasp/canopen_sim/simulated_drive.hpp"

namespace softgrasp::canopen_sim {

struct GripperConfig {
  /// The drive (node id, limits in m/s and m/s², counts_per_unit = counts per
  /// metre, initial_position = initial opening [m], contact current, ...);
  /// its stops are set from max_opening.
  DriveConfig drive = default_drive();
  /// The widest opening (the open end stop). [m]
  double max_opening = 0.08;
  /// An object between the jaws from the start (place_object); none if empty.
  /// (A jam from the start: drive.faults.blocked.) [m]
  std::optional<double> object_width;

  static DriveConfig default_drive() {
    DriveConfig d;
    d.node_id = 7;
    d.counts_per_unit = 1.0e6;  // 1 µm per count
    d.max_velocity = 0.1;
    d.max_acceleration = 1.0;
    d.lag_time_constant = 0.005;
    d.following_error_window = 2000;
    d.following_error_timeout_ms = 200;
    d.initial_position = 0.04;
    d.position_window = 20;
    d.device_name = "softgrasp simulated CiA 402 gripper";
    return d;
  }
};

class SimulatedGripper final : public SimulatedDrive {
 public:
  explicit SimulatedGripper(const GripperConfig& config);

  /// An object of `width` [m] between the jaws (replaces any other).
  void place_object(double width) noexcept;
  void remove_object() noexcept;
  /// Jammed: the jaws cannot move at all, at any opening.
  void set_jammed(bool jammed) noexcept { set_blocked(jammed); }
  /// The jaw opening the model holds. [m]
  [[nodiscard]] double opening() const noexcept;
};

}  // namespace softgrasp::canopen_sim
