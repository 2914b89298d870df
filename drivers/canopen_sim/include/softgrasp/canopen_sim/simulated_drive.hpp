#pragma once
// A simulated CiA 402 servo drive on a CAN bus: the device the arm driver's
// mock backend and the hardware-in-the-loop cell talk to. It speaks CiA 301
// (NMT slave, heartbeat producer, SDO server, SYNC-driven PDOs, EMCY) and
// CiA 402 (the power drive state machine, profile position and cyclic
// synchronous position) and moves a motor model (velocity and acceleration
// limits, first-order lag) in bus time. A master written from the
// specifications works against it unchanged. Design: drivers/canopen_sim/README.md.
//
// The node sees nothing of the bus but on_frame/on_time and the Transmitter
// it is handed, so the same object answers on the in-process VirtualBus and,
// through a small adapter, on a SocketCAN interface.
//
// Real-time contract: construction allocates (and throws core::InputError on
// a bad config); on_frame, on_time and the fault-injection calls never
// allocate, never block and never throw. The fault-injection calls and the
// gripper's object/jam calls are safe from any thread (they set atomics the
// node reads at its next on_frame/on_time); the observers (state(),
// position_counts(), ...) read plain members: call them from the thread
// that drives the bus.

#include <cstdint>
#include <limits>
#include <memory>
#include <string>

#include "softgrasp/can/virtual_bus.hpp"
#include "softgrasp/canopen/protocol.hpp"

namespace softgrasp::canopen_sim {

/// Which frames a silenced node withholds (it keeps running and keeps its state).
enum class Silence : std::uint8_t {
  kNone = 0,
  kHeartbeat = 1,  ///< heartbeats only: the master's heartbeat consumer times out
  kAll = 2,        ///< every frame (a broken transceiver): heartbeat, SDO, PDO, EMCY
};

/// Faults a config can ask for from the start (each also has a call on the node).
struct DriveFaults {
  /// No boot-up and no answer to anything (a node that never powers up).
  bool never_boot = false;
  Silence silence = Silence::kNone;
  /// The motor cannot move: the following error grows until the drive faults.
  bool blocked = false;
  /// TPDOs are not sent (the rest of the node works).
  bool drop_tpdos = false;
  /// Every SDO access to this index (any sub-index) is aborted with
  /// `sdo_abort_code`; 0 = none.
  std::uint16_t sdo_abort_index = 0;
  std::uint32_t sdo_abort_code = 0;
};

struct DriveConfig {
  /// CANopen node id, 1..127.
  canopen::NodeId node_id = 1;
  /// Encoder counts per unit of the joint: per radian (rotary) or per metre (linear). [counts/rad | counts/m]
  double counts_per_unit = 10000.0;
  /// Motor velocity limit. [rad/s | m/s]
  double max_velocity = 2.0;
  /// Motor acceleration limit (also the deceleration of quick stop options 3, 4, 7, 8). [rad/s² | m/s²]
  double max_acceleration = 20.0;
  /// Time constant of the first-order lag between demand and motor. [s]
  double lag_time_constant = 0.005;
  /// Following error window 0x6065 after reset; 0xFFFFFFFF switches the check off. [counts]
  std::uint32_t following_error_window = 2000;
  /// Following error time-out 0x6066 after reset. [ms]
  std::uint16_t following_error_timeout_ms = 50;
  /// Producer heartbeat time 0x1017 after reset; 0 = no heartbeat. [ms]
  std::uint16_t heartbeat_ms = 100;
  /// Motor position at power-on. [rad | m]
  double initial_position = 0.0;
  /// |target − actual| at or below which the statusword shows target reached. [counts]
  std::uint32_t position_window = 10;
  /// 0x6078 while the motor pushes against a stop or a blocked joint. [per mille of rated current]
  std::int16_t contact_current = 800;
  /// 0x6078 while the motor moves freely. [per mille of rated current]
  std::int16_t moving_current = 50;
  /// Hard stops of the axis (motor positions it cannot pass); infinite = none. [rad | m]
  double lower_stop = -std::numeric_limits<double>::infinity();
  double upper_stop = std::numeric_limits<double>::infinity();
  /// The motion model's integration step (bus time is integrated in steps of at most this). [s]
  double integration_step = 0.0002;
  /// A segmented SDO transfer with no frame for this long is aborted (0x05040000). [s]
  double sdo_timeout = 1.0;
  /// 0x1000 device type: CiA 402 servo drive.
  std::uint32_t device_type = 0x00020192;
  /// 0x1018 identity.
  std::uint32_t vendor_id = 0x00000000;
  std::uint32_t product_code = 0x00000402;
  std::uint32_t revision = 0x00010000;
  std::uint32_t serial_number = 1;
  /// 0x1008 manufacturer device name (at most 64 bytes).
  std::string device_name = "softgrasp simulated CiA 402 servo";
  DriveFaults faults;
};

/// What the drive is doing, for tests and the mock's diagnostics.
struct DriveSnapshot {
  canopen::NmtState nmt = canopen::NmtState::kBootUp;
  canopen::DriveState drive = canopen::DriveState::kNotReadyToSwitchOn;
  std::uint16_t statusword = 0;
  std::int8_t mode_display = 0;
  std::int32_t position = 0;         ///< 0x6064 [counts]
  std::int32_t velocity = 0;         ///< 0x606C [counts/s]
  std::int32_t following_error = 0;  ///< 0x60F4 [counts]
  std::int16_t current = 0;          ///< 0x6078 [per mille]
  std::uint16_t error_code = 0;      ///< 0x603F
  std::uint8_t error_register = 0;   ///< 0x1001
  double motor_position = 0.0;       ///< the model's exact position [counts]
};

class SimulatedDrive : public can::VirtualNode {
 public:
  explicit SimulatedDrive(const DriveConfig& config);
  ~SimulatedDrive() override;
  SimulatedDrive(const SimulatedDrive&) = delete;
  SimulatedDrive& operator=(const SimulatedDrive&) = delete;
  SimulatedDrive(SimulatedDrive&&) = delete;
  SimulatedDrive& operator=(SimulatedDrive&&) = delete;

  void on_frame(const can::CanFrame& frame, can::Transmitter& tx) noexcept override;
  void on_time(can::Transmitter& tx) noexcept override;

  [[nodiscard]] DriveSnapshot snapshot() const noexcept;
  [[nodiscard]] canopen::NodeId node_id() const noexcept;

  // --- Fault injection (any thread; takes effect at the next on_frame/on_time).
  /// Sends EMCY `code` with `error_register` (the generic bit is added) and
  /// enters fault reaction → fault. `persistent`: the cause stays until
  /// clear_fault_cause(), so a fault reset before that leaves the drive in fault.
  void inject_fault(std::uint16_t code, std::uint8_t error_register, bool persistent = false) noexcept;
  void clear_fault_cause() noexcept;
  void set_silence(Silence silence) noexcept;
  /// true: the node never boots and ignores everything; false again: it
  /// powers up (boot-up, pre-operational) at its next on_time.
  void set_never_boot(bool never_boot) noexcept;
  void set_blocked(bool blocked) noexcept;
  void set_drop_tpdos(bool drop) noexcept;
  /// Every SDO access to `index` is aborted with `code`; index 0 clears.
  void set_sdo_abort(std::uint16_t index, std::uint32_t code) noexcept;

 protected:
  /// A stop the motor cannot pass below (the gripper's object), in counts;
  /// NaN removes it. The config's hard stops stay.
  void set_lower_obstacle(double counts) noexcept;
  [[nodiscard]] double counts_per_unit() const noexcept;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace softgrasp::canopen_sim
