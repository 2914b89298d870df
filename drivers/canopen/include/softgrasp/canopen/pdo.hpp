#pragma once
// PDOs: their configuration by SDO at boot (CiA 301, the PDO mapping parameter's
// mapping procedure) and the arm's PDOs' encoders and decoders.
//
// The configuration of one PDO, in the order CiA 301 prescribes so that a
// device never runs a half-written mapping:
//   1. communication parameter sub 1 (COB-ID) with bit 31 set: PDO invalid;
//   2. mapping sub 0 = 0: mapping disabled;
//   3. mapping sub 1..n = index << 16 | sub-index << 8 | bit length;
//   4. mapping sub 0 = n;
//   5. communication parameter sub 2 = transmission type (1: every SYNC);
//   6. communication parameter sub 1 = the COB-ID without bit 31: valid.
// RPDO n: 0x1400 + n-1 / 0x1600 + n-1; TPDO n: 0x1800 + n-1 / 0x1A00 + n-1.
//
// The arm's mapping (every drive, joints and gripper):
//   RPDO1 (master → drive, 6 bytes) = controlword 0x6040 (16) + target position 0x607A (32)
//   TPDO1 (drive → master, 6 bytes) = statusword 0x6041 (16) + position actual 0x6064 (32)
//   TPDO2 (drive → master, 4 bytes) = velocity actual 0x606C (32)
// Statusword, position and velocity are 80 bits, more than a classic CAN
// frame's 64, hence two TPDOs; both are synchronous (type 1), so both
// describe the same SYNC instant. Other PDOs of the drive are left as the
// drive has them (a drive with more PDOs enabled by default sends them too;
// the master ignores their COB-IDs).
//
// Real-time contract: configure_* is setup (blocking SDO, throws);
// the encoders and decoders never allocate, never throw. Little-endian.

#include <array>
#include <cstdint>
#include <span>

#include "softgrasp/can/can_frame.hpp"
#include "softgrasp/canopen/protocol.hpp"

namespace softgrasp::canopen {

class SdoSession;

/// One mapped object.
struct PdoEntry {
  std::uint16_t index = 0;
  std::uint8_t sub = 0;
  std::uint8_t bits = 0;  ///< length in bits (8, 16, 32)
};

/// The mapping parameter's value of an entry: index << 16 | sub << 8 | bits.
[[nodiscard]] constexpr std::uint32_t mapping_value(const PdoEntry& entry) noexcept {
  return static_cast<std::uint32_t>(entry.index) << 16 | static_cast<std::uint32_t>(entry.sub) << 8 |
         entry.bits;
}

enum class PdoDirection : std::uint8_t {
  kReceive,   ///< RPDO: master → drive
  kTransmit,  ///< TPDO: drive → master
};

struct PdoConfig {
  PdoDirection direction = PdoDirection::kReceive;
  int number = 1;            ///< 1..4 (the pre-defined connection set's PDOs)
  std::uint32_t cob_id = 0;  ///< 11-bit identifier
  std::uint8_t transmission_type = od::kTransmissionSyncEvery;
  std::span<const PdoEntry> entries;  ///< 1..8 entries, at most 64 bits together
};

/// Writes one PDO's configuration by the procedure above. Throws
/// core::InputError for a config that cannot be a PDO, core::SystemError
/// when the node refuses (the message names the object and the abort code).
void configure_pdo(SdoSession& session, const PdoConfig& config);

namespace arm_pdo {
inline constexpr std::array<PdoEntry, 2> kRpdo1{{{od::kControlword, 0, 16}, {od::kTargetPosition, 0, 32}}};
inline constexpr std::array<PdoEntry, 2> kTpdo1{
    {{od::kStatusword, 0, 16}, {od::kPositionActualValue, 0, 32}}};
inline constexpr std::array<PdoEntry, 1> kTpdo2{{{od::kVelocityActualValue, 0, 32}}};
}  // namespace arm_pdo

/// RPDO1, TPDO1 and TPDO2 of the arm's mapping, on the node's default COB-IDs.
void configure_arm_pdos(SdoSession& session);

/// RPDO1's contents.
struct ArmCommand {
  std::uint16_t controlword = 0;
  std::int32_t target_position = 0;  ///< [position units]
};

/// TPDO1 and TPDO2's contents.
struct ArmFeedback {
  std::uint16_t statusword = 0;
  std::int32_t position_actual = 0;  ///< [position units]
  std::int32_t velocity_actual = 0;  ///< [position units / s]
};

[[nodiscard]] can::CanFrame encode_rpdo1(NodeId node, const ArmCommand& command) noexcept;
/// False if the frame is shorter than the mapping (6 bytes); `out` is then unchanged.
bool decode_tpdo1(const can::CanFrame& frame, ArmFeedback& out) noexcept;
/// False if shorter than 4 bytes.
bool decode_tpdo2(const can::CanFrame& frame, ArmFeedback& out) noexcept;

}  // namespace softgrasp::canopen
