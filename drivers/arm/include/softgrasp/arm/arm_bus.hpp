#pragma once
// The arm's CAN bus as the config names it, and the boot of its drives
// (setup only: allocates, blocks, throws).
//
//  - backend socketcan: a SocketCanChannel on can.interface;
//  - backend mock: a VirtualBus in this process with a simulated CiA 402
//    drive per joint and a simulated gripper (drivers/canopen_sim), started
//    at mock.initial_joints_rad, the jaws open, mock.object_width_m of
//    tissue between them when they close. The drives are real CANopen
//    peers: the master boots and runs them exactly as it would real ones.
//
// boot() runs canopen::boot_node for every node (NMT reset, boot-up, the
// CiA 402 check, heartbeat, PDO mapping, CSP, following error window, NMT
// start); a node that does not boot is a core::SystemError naming it. The
// cycle (ArmCycle) then enables the drives over their RPDOs.

#include <array>
#include <memory>

#include "softgrasp/arm/arm_config.hpp"
#include "softgrasp/can/can_channel.hpp"
#include "softgrasp/can/virtual_bus.hpp"

namespace softgrasp::canopen_sim {
class SimulatedDrive;
class SimulatedGripper;
}  // namespace softgrasp::canopen_sim

namespace softgrasp::arm {

class ArmBus {
 public:
  /// `bus_clock` is the mock bus's (tests step it by hand); SocketCAN uses CLOCK_MONOTONIC.
  ArmBus(const ArmConfig& config, can::ClockFn bus_clock = &can::monotonic_now_ns);
  ~ArmBus();
  ArmBus(const ArmBus&) = delete;
  ArmBus& operator=(const ArmBus&) = delete;
  ArmBus(ArmBus&&) = delete;
  ArmBus& operator=(ArmBus&&) = delete;

  /// Boots every drive; throws core::SystemError naming the node that failed.
  void boot();

  [[nodiscard]] can::CanChannel& channel() noexcept { return *channel_; }
  [[nodiscard]] can::ClockFn clock() const noexcept { return clock_; }

  /// The mock's simulated drives (nullptr on SocketCAN): fault injection in tests.
  [[nodiscard]] canopen_sim::SimulatedDrive* mock_joint(std::size_t i) noexcept;
  [[nodiscard]] canopen_sim::SimulatedGripper* mock_gripper() noexcept;
  [[nodiscard]] can::VirtualBus* mock_bus() noexcept { return virtual_bus_.get(); }

 private:
  ArmConfig config_;
  can::ClockFn clock_;
  std::unique_ptr<can::VirtualBus> virtual_bus_;
  std::array<std::unique_ptr<canopen_sim::SimulatedDrive>, kJointCount> joints_;
  std::unique_ptr<canopen_sim::SimulatedGripper> gripper_;
  std::unique_ptr<can::CanChannel> channel_;
};

}  // namespace softgrasp::arm
