#pragma once
// The boot of one drive, at setup (blocking, every step with a timeout):
//   1. NMT reset communication → wait for its boot-up frame (0x700 + node, [0x00]);
//   2. read 0x1000:00 device type: the low 16 bits must be 0x0192 (CiA 402);
//   3. write 0x1017:00 producer heartbeat time;
//   4. the arm's PDO mapping (pdo.hpp: RPDO1, TPDO1, TPDO2, every SYNC);
//   5. write 0x6060:00 modes of operation (8 CSP for the joints, 1 profile
//      position for the gripper) and read 0x6061:00 back: it must show it;
//   6. write 0x6065:00 following error window (if configured);
//   7. NMT start: the node goes operational and its PDOs run.
// Enabling the power stage is not part of the boot: the cycle does it
// (Cia402Drive, through RPDO1), so a booted drive is operational but
// switched off.
//
// Errors: a node that never boots is a core::SystemError naming the node
// and how long was waited; a device that is not a CiA 402 drive (usually a
// wrong node id in the config) is a core::InputError; a refused SDO is the
// SdoSession's SystemError (node, object, abort code's name).

#include <cstdint>

#include "softgrasp/can/can_channel.hpp"
#include "softgrasp/can/virtual_bus.hpp"
#include "softgrasp/canopen/protocol.hpp"

namespace softgrasp::canopen {

struct BootSettings {
  NodeId node = 0;
  OperationMode mode = OperationMode::kCyclicSynchronousPosition;
  /// Written to 0x1017 (the consumer expects this period). [ms]
  std::uint16_t heartbeat_period_ms = 100;
  /// Written to 0x6065 when > 0, else the drive's own is kept. [position units]
  std::uint32_t following_error_window = 0;
  /// How long to wait for the boot-up frame. [ns]
  std::int64_t boot_timeout_ns = 2'000'000'000;
  /// Per SDO response. [ns]
  std::int64_t sdo_timeout_ns = 100'000'000;
};

struct BootReport {
  std::uint32_t device_type = 0;                                   ///< 0x1000:00
  OperationMode mode = OperationMode::kCyclicSynchronousPosition;  ///< 0x6061:00 as read back
};

/// Boots one node (steps above). `clock`: the channel's clock.
BootReport boot_node(can::CanChannel& channel, const BootSettings& settings,
                     can::ClockFn clock = &can::monotonic_now_ns);

/// The CiA 402 device profile number in the low 16 bits of 0x1000.
inline constexpr std::uint16_t kCia402Profile = 0x0192;

}  // namespace softgrasp::canopen
