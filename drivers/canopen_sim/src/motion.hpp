#pragma once
// The drive's motor and its set-point generators, in counts and seconds.
// Pure arithmetic on a few doubles: the drive integrates them in steps of
// bus time; nothing here allocates or reads a clock.

#include <cstdint>
#include <limits>

namespace softgrasp::canopen_sim {

struct MotorLimits {
  double max_velocity = 0.0;      ///< [counts/s]
  double max_acceleration = 0.0;  ///< [counts/s²]
  double lag = 0.0;               ///< first-order lag time constant [s]
};

/// Where the motor cannot go: hard stops (an object between gripper jaws
/// is a lower stop) or a blocked joint. [counts]
struct MotorStops {
  double lower = -std::numeric_limits<double>::infinity();
  double upper = std::numeric_limits<double>::infinity();
  bool blocked = false;
};

/// The motor: follows a reference through a first-order lag, its velocity
/// limited to ±max_velocity and changing by at most max_acceleration·dt per
/// step, and slowed early enough to meet the reference (so the limits do
/// not make it overshoot): the speed relative to the reference's own
/// velocity stays below what the acceleration limit can take back over the
/// remaining distance.
class Motor {
 public:
  /// One step of `dt` seconds towards `reference`, which moves at `reference_velocity` [counts/s].
  void follow(double reference, double reference_velocity, double dt, const MotorLimits& limits,
              const MotorStops& stops) noexcept;
  /// One step of braking at `deceleration` (>0); true once at rest.
  bool brake(double deceleration, double dt, const MotorStops& stops) noexcept;
  /// No torque: the motor stays where it is.
  void release() noexcept {
    velocity_ = 0.0;
    pressing_ = false;
  }
  void place(double position) noexcept {
    position_ = position;
    velocity_ = 0.0;
    pressing_ = false;
  }

  [[nodiscard]] double position() const noexcept { return position_; }
  [[nodiscard]] double velocity() const noexcept { return velocity_; }
  /// The last step pushed against a stop (or a blocked joint) towards the reference.
  [[nodiscard]] bool pressing() const noexcept { return pressing_; }

 private:
  void move(double dt, double reference, const MotorStops& stops) noexcept;

  double position_ = 0.0;
  double velocity_ = 0.0;
  bool pressing_ = false;
};

/// The profile position set-point generator (CiA 402 pp): from the demand's
/// position and velocity to the target with the profile velocity and
/// acceleration (a trapezoid, or a triangle for short moves); a new target
/// mid-move continues from the current demand.
class ProfileGenerator {
 public:
  void reset(double position) noexcept {
    position_ = position;
    velocity_ = 0.0;
    target_ = position;
    active_ = false;
  }
  void start(double target) noexcept {
    target_ = target;
    active_ = true;
  }
  /// One step of `dt` [s] with the profile velocity [counts/s] and acceleration [counts/s²];
  /// `halt`: brake to rest with the acceleration and wait there (the move stays active).
  void step(double dt, double velocity, double acceleration, bool halt = false) noexcept;

  [[nodiscard]] double position() const noexcept { return position_; }
  [[nodiscard]] double velocity() const noexcept { return velocity_; }
  [[nodiscard]] double target() const noexcept { return target_; }
  /// Still moving towards the target.
  [[nodiscard]] bool active() const noexcept { return active_; }

 private:
  double position_ = 0.0;
  double velocity_ = 0.0;
  double target_ = 0.0;
  bool active_ = false;
};

}  // namespace softgrasp::canopen_sim
