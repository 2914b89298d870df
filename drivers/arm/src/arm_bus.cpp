#include "softgrasp/arm/arm_bus.hpp"

#include <cmath>
#include <numbers>

#include "softgrasp/can/socketcan_channel.hpp"
#include "softgrasp/canopen/boot.hpp"
#include "softgrasp/canopen_sim/simulated_drive.hpp"
#include "softgrasp/canopen_sim/simulated_gripper.hpp"

namespace softgrasp::arm {
namespace {

std::uint16_t milliseconds(double seconds) { return static_cast<std::uint16_t>(std::lround(seconds * 1e3)); }

}  // namespace

ArmBus::ArmBus(const ArmConfig& config, can::ClockFn bus_clock) : config_(config), clock_(bus_clock) {
  if (config.can.backend == CanBackend::kSocketCan) {
    clock_ = &can::monotonic_now_ns;
    channel_ = can::SocketCanChannel::open(config.can.interface);
    return;
  }
  can::VirtualBusOptions options;
  options.clock = clock_;
  virtual_bus_ = std::make_unique<can::VirtualBus>(options);
  for (std::size_t i = 0; i < kJointCount; ++i) {
    canopen_sim::DriveConfig d;
    d.node_id = config.drives[i].node_id;
    d.counts_per_unit = config.drives[i].counts_per_rad;
    // The motor can do a little more than the driver asks (the driver's limiter shapes the motion).
    d.max_velocity = 1.5 * config.kinematics.joints[i].max_speed_rad_s;
    d.max_acceleration = 2.0 * config.kinematics.joints[i].max_acceleration_rad_s2;
    d.lag_time_constant = config.mock.lag_s;
    d.initial_position = config.mock.initial_joints_rad[i];
    d.heartbeat_ms = milliseconds(config.can.heartbeat_period_s);
    d.serial_number = static_cast<std::uint32_t>(i + 1);
    joints_[i] = std::make_unique<canopen_sim::SimulatedDrive>(d);
    virtual_bus_->attach(*joints_[i]);
  }
  canopen_sim::GripperConfig g;
  g.drive.node_id = config.gripper.node_id;
  g.drive.counts_per_unit = config.gripper.counts_per_m;
  g.drive.max_velocity = 2.0 * config.gripper.speed_m_s;
  g.drive.max_acceleration = 2.0 * config.gripper.acceleration_m_s2;
  g.drive.lag_time_constant = config.mock.lag_s;
  g.drive.initial_position = config.gripper.open_m;
  g.drive.heartbeat_ms = milliseconds(config.can.heartbeat_period_s);
  g.max_opening = config.gripper.open_m;
  if (config.mock.object_width_m > 0.0) g.object_width = config.mock.object_width_m;
  gripper_ = std::make_unique<canopen_sim::SimulatedGripper>(g);
  virtual_bus_->attach(*gripper_);
  channel_ = virtual_bus_->open_channel(config.name);
}

ArmBus::~ArmBus() {
  // The channel and the nodes go before the bus they are on.
  channel_.reset();
  if (virtual_bus_) {
    for (auto& j : joints_) {
      if (j) virtual_bus_->detach(*j);
    }
    if (gripper_) virtual_bus_->detach(*gripper_);
  }
}

void ArmBus::boot() {
  const auto ns = [](double s) { return static_cast<std::int64_t>(std::llround(s * 1e9)); };
  canopen::BootSettings b;
  b.heartbeat_period_ms = milliseconds(config_.can.heartbeat_period_s);
  b.boot_timeout_ns = ns(config_.can.boot_timeout_s);
  b.sdo_timeout_ns = ns(config_.can.sdo_timeout_s);
  for (std::size_t i = 0; i < kJointCount; ++i) {
    b.node = config_.drives[i].node_id;
    b.mode = canopen::OperationMode::kCyclicSynchronousPosition;
    b.following_error_window = static_cast<std::uint32_t>(
        std::llround(config_.drives[i].following_error_window_rad * config_.drives[i].counts_per_rad));
    (void)canopen::boot_node(*channel_, b, clock_);
  }
  // The gripper's squeeze is a following error by design: its drive's window
  // is four squeezes wide, so only a jaw that runs away faults the drive.
  b.node = config_.gripper.node_id;
  b.mode = canopen::OperationMode::kCyclicSynchronousPosition;
  b.following_error_window = static_cast<std::uint32_t>(
      std::llround(4.0 * config_.gripper.blocked_following_error_m * config_.gripper.counts_per_m));
  (void)canopen::boot_node(*channel_, b, clock_);
}

canopen_sim::SimulatedDrive* ArmBus::mock_joint(std::size_t i) noexcept {
  return i < kJointCount ? joints_[i].get() : nullptr;
}

canopen_sim::SimulatedGripper* ArmBus::mock_gripper() noexcept { return gripper_.get(); }

}  // namespace softgrasp::arm
