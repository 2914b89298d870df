#pragma once
// CANopen's wire constants (CiA 301 v4.2 and CiA 402 v4.1), shared by the
// master (the arm driver) and the simulated drives of the virtual bus, so
// both sides name the same numbers once. Only the subset the arm driver
// uses; values are the specifications'.

#include <cstdint>
#include <string_view>

namespace softgrasp::canopen {

/// A CANopen node id, 1..127.
using NodeId = std::uint8_t;
inline constexpr NodeId kMaxNodeId = 127;

// --- Pre-defined connection set (CiA 301 §7.3.5): function code + node id.
namespace cob {
inline constexpr std::uint32_t kNmt = 0x000;
inline constexpr std::uint32_t kSync = 0x080;
inline constexpr std::uint32_t kEmcyBase = 0x080;
inline constexpr std::uint32_t kTpdo1Base = 0x180;
inline constexpr std::uint32_t kRpdo1Base = 0x200;
inline constexpr std::uint32_t kSdoServerToClientBase = 0x580;  ///< SDO responses (tx of the server)
inline constexpr std::uint32_t kSdoClientToServerBase = 0x600;  ///< SDO requests (rx of the server)
inline constexpr std::uint32_t kHeartbeatBase = 0x700;
/// Bit 31 of a PDO COB-ID entry (0x1400/0x1800 sub 1): the PDO is not valid.
inline constexpr std::uint32_t kPdoInvalid = 0x80000000U;

[[nodiscard]] constexpr std::uint32_t emcy(NodeId node) noexcept { return kEmcyBase + node; }
/// TPDO n (1..4) of a node: 0x180, 0x280, 0x380, 0x480 + node.
[[nodiscard]] constexpr std::uint32_t tpdo(int n, NodeId node) noexcept {
  return kTpdo1Base + 0x100U * static_cast<std::uint32_t>(n - 1) + node;
}
/// RPDO n (1..4) of a node: 0x200, 0x300, 0x400, 0x500 + node.
[[nodiscard]] constexpr std::uint32_t rpdo(int n, NodeId node) noexcept {
  return kRpdo1Base + 0x100U * static_cast<std::uint32_t>(n - 1) + node;
}
[[nodiscard]] constexpr std::uint32_t sdo_request(NodeId node) noexcept {
  return kSdoClientToServerBase + node;
}
[[nodiscard]] constexpr std::uint32_t sdo_response(NodeId node) noexcept {
  return kSdoServerToClientBase + node;
}
[[nodiscard]] constexpr std::uint32_t heartbeat(NodeId node) noexcept { return kHeartbeatBase + node; }
}  // namespace cob

// --- NMT (CiA 301 §7.2.8.3.1): frame 0x000, [command, node id (0 = all)].
enum class NmtCommand : std::uint8_t {
  kStart = 0x01,
  kStop = 0x02,
  kEnterPreOperational = 0x80,
  kResetNode = 0x81,
  kResetCommunication = 0x82,
};

/// The state byte of a heartbeat / boot-up frame (CiA 301 §7.2.8.3.2).
enum class NmtState : std::uint8_t {
  kBootUp = 0x00,
  kStopped = 0x04,
  kOperational = 0x05,
  kPreOperational = 0x7F,
};

// --- SDO command bytes (CiA 301 §7.2.4.3): the top three bits are the specifier.
namespace sdo {
inline constexpr std::uint8_t kSpecifierMask = 0xE0;
// Client -> server.
inline constexpr std::uint8_t kClientDownloadSegment = 0x00;   ///< ccs 0
inline constexpr std::uint8_t kClientInitiateDownload = 0x20;  ///< ccs 1
inline constexpr std::uint8_t kClientInitiateUpload = 0x40;    ///< ccs 2
inline constexpr std::uint8_t kClientUploadSegment = 0x60;     ///< ccs 3
inline constexpr std::uint8_t kAbort = 0x80;                   ///< cs 4, both directions
// Server -> client.
inline constexpr std::uint8_t kServerUploadSegment = 0x00;     ///< scs 0
inline constexpr std::uint8_t kServerDownloadSegment = 0x20;   ///< scs 1
inline constexpr std::uint8_t kServerInitiateUpload = 0x40;    ///< scs 2
inline constexpr std::uint8_t kServerInitiateDownload = 0x60;  ///< scs 3
// Flag bits of the initiate frames.
inline constexpr std::uint8_t kSizeIndicated = 0x01;  ///< s
inline constexpr std::uint8_t kExpedited = 0x02;      ///< e
/// n: bytes 4..7 not holding data, in bits 2..3 of an expedited initiate.
[[nodiscard]] constexpr std::uint8_t expedited_unused(std::uint8_t command) noexcept {
  return (command >> 2) & 0x3;
}
// Flag bits of the segment frames.
inline constexpr std::uint8_t kToggle = 0x10;       ///< t
inline constexpr std::uint8_t kLastSegment = 0x01;  ///< c: no more segments
/// n: bytes 1..7 of a segment not holding data, in bits 1..3.
[[nodiscard]] constexpr std::uint8_t segment_unused(std::uint8_t command) noexcept {
  return (command >> 1) & 0x7;
}
}  // namespace sdo

/// SDO abort codes (CiA 301 §7.2.4.3.17), the ones a drive may send.
enum class SdoAbort : std::uint32_t {
  kToggleBitNotAlternated = 0x05030000,
  kTimedOut = 0x05040000,
  kInvalidCommandSpecifier = 0x05040001,
  kOutOfMemory = 0x05040005,
  kUnsupportedAccess = 0x06010000,
  kReadOfWriteOnly = 0x06010001,
  kWriteOfReadOnly = 0x06010002,
  kObjectDoesNotExist = 0x06020000,
  kCannotBeMapped = 0x06040041,
  kPdoLengthExceeded = 0x06040042,
  kParameterIncompatibility = 0x06040043,
  kHardwareError = 0x06060000,
  kLengthMismatch = 0x06070010,
  kLengthTooHigh = 0x06070012,
  kLengthTooLow = 0x06070013,
  kSubIndexDoesNotExist = 0x06090011,
  kValueRangeExceeded = 0x06090030,
  kValueTooHigh = 0x06090031,
  kValueTooLow = 0x06090032,
  kGeneralError = 0x08000000,
  kCannotStore = 0x08000020,
  kCannotStoreLocalControl = 0x08000021,
  kCannotStoreDeviceState = 0x08000022,
};

/// The specification's name of an abort code ("object does not exist in the
/// object dictionary"); "unknown abort code" for others.
[[nodiscard]] std::string_view to_string(SdoAbort code) noexcept;

// --- Object dictionary indices the arm driver uses.
namespace od {
// CiA 301 communication profile.
inline constexpr std::uint16_t kDeviceType = 0x1000;
inline constexpr std::uint16_t kErrorRegister = 0x1001;
inline constexpr std::uint16_t kCobIdSync = 0x1005;
inline constexpr std::uint16_t kCommunicationCyclePeriod = 0x1006;  ///< [us]
inline constexpr std::uint16_t kConsumerHeartbeatTime = 0x1016;     ///< sub n: node id << 16 | time [ms]
inline constexpr std::uint16_t kProducerHeartbeatTime = 0x1017;     ///< [ms]
inline constexpr std::uint16_t kIdentity = 0x1018;
inline constexpr std::uint16_t kRpdoCommunicationBase =
    0x1400;  ///< + n-1; sub 1 COB-ID, sub 2 transmission type
inline constexpr std::uint16_t kRpdoMappingBase =
    0x1600;  ///< + n-1; sub 0 count, sub k: index<<16 | sub<<8 | bits
inline constexpr std::uint16_t kTpdoCommunicationBase = 0x1800;
inline constexpr std::uint16_t kTpdoMappingBase = 0x1A00;
/// PDO transmission type: synchronous, every SYNC.
inline constexpr std::uint8_t kTransmissionSyncEvery = 0x01;
// CiA 402 drive profile.
inline constexpr std::uint16_t kErrorCode = 0x603F;
inline constexpr std::uint16_t kControlword = 0x6040;
inline constexpr std::uint16_t kStatusword = 0x6041;
inline constexpr std::uint16_t kQuickStopOptionCode = 0x605A;
inline constexpr std::uint16_t kModesOfOperation = 0x6060;
inline constexpr std::uint16_t kModesOfOperationDisplay = 0x6061;
inline constexpr std::uint16_t kPositionActualValue = 0x6064;
inline constexpr std::uint16_t kFollowingErrorWindow = 0x6065;
inline constexpr std::uint16_t kFollowingErrorTimeOut = 0x6066;  ///< [ms]
inline constexpr std::uint16_t kVelocityActualValue = 0x606C;
inline constexpr std::uint16_t kTargetPosition = 0x607A;
inline constexpr std::uint16_t kProfileVelocity = 0x6081;
inline constexpr std::uint16_t kProfileAcceleration = 0x6083;
inline constexpr std::uint16_t kQuickStopDeceleration = 0x6085;
inline constexpr std::uint16_t kPositionEncoderResolution = 0x608F;
inline constexpr std::uint16_t kGearRatio = 0x6091;
inline constexpr std::uint16_t kFeedConstant = 0x6092;
inline constexpr std::uint16_t kFollowingErrorActualValue = 0x60F4;
inline constexpr std::uint16_t kCurrentActualValue = 0x6078;  ///< per mille of rated current
}  // namespace od

/// Modes of operation (0x6060).
enum class OperationMode : std::int8_t {
  kProfilePosition = 1,
  kProfileVelocity = 3,
  kHoming = 6,
  kCyclicSynchronousPosition = 8,
};

// --- CiA 402 controlword commands (§6.1.1, table 30) and statusword bits.
namespace cw {
inline constexpr std::uint16_t kShutdown = 0x0006;
inline constexpr std::uint16_t kSwitchOn = 0x0007;
inline constexpr std::uint16_t kEnableOperation = 0x000F;
inline constexpr std::uint16_t kDisableVoltage = 0x0000;
inline constexpr std::uint16_t kQuickStop = 0x0002;
inline constexpr std::uint16_t kDisableOperation = 0x0007;
inline constexpr std::uint16_t kFaultReset = 0x0080;  ///< acts on the rising edge of bit 7
/// Profile position mode: bit 4 new set-point, bit 5 change set immediately.
inline constexpr std::uint16_t kNewSetPoint = 0x0010;
inline constexpr std::uint16_t kChangeSetImmediately = 0x0020;
}  // namespace cw

namespace sw {
inline constexpr std::uint16_t kReadyToSwitchOn = 1U << 0;
inline constexpr std::uint16_t kSwitchedOn = 1U << 1;
inline constexpr std::uint16_t kOperationEnabled = 1U << 2;
inline constexpr std::uint16_t kFault = 1U << 3;
inline constexpr std::uint16_t kVoltageEnabled = 1U << 4;
inline constexpr std::uint16_t kQuickStop = 1U << 5;  ///< 0 = quick stop active
inline constexpr std::uint16_t kSwitchOnDisabled = 1U << 6;
inline constexpr std::uint16_t kWarning = 1U << 7;
inline constexpr std::uint16_t kRemote = 1U << 9;
inline constexpr std::uint16_t kTargetReached = 1U << 10;
inline constexpr std::uint16_t kInternalLimitActive = 1U << 11;
/// CSP: drive follows the command value; PP: set-point acknowledge.
inline constexpr std::uint16_t kOperationModeSpecific12 = 1U << 12;
/// CSP / PP: following error.
inline constexpr std::uint16_t kFollowingError = 1U << 13;
}  // namespace sw

/// The CiA 402 power drive state machine's states (§6.1.1, figure 12).
enum class DriveState : std::uint8_t {
  kNotReadyToSwitchOn,
  kSwitchOnDisabled,
  kReadyToSwitchOn,
  kSwitchedOn,
  kOperationEnabled,
  kQuickStopActive,
  kFaultReactionActive,
  kFault,
};

/// The state a statusword shows (table 31's masks).
[[nodiscard]] DriveState decode_statusword(std::uint16_t statusword) noexcept;
[[nodiscard]] std::string_view to_string(DriveState state) noexcept;

// --- EMCY (CiA 301 §7.2.7.3.1): bytes 0-1 error code (LE), byte 2 error register.
namespace emcy_code {
inline constexpr std::uint16_t kNoError = 0x0000;  ///< error reset
inline constexpr std::uint16_t kGeneric = 0x1000;
inline constexpr std::uint16_t kContinuousOverCurrent = 0x2310;
inline constexpr std::uint16_t kDcLinkOverVoltage = 0x3210;
inline constexpr std::uint16_t kDcLinkUnderVoltage = 0x3220;
inline constexpr std::uint16_t kDriveTemperature = 0x4310;
inline constexpr std::uint16_t kMotorBlocked = 0x7121;
inline constexpr std::uint16_t kEncoderBroken = 0x7305;
inline constexpr std::uint16_t kCanOverrun = 0x8110;
inline constexpr std::uint16_t kCanErrorPassive = 0x8120;
inline constexpr std::uint16_t kHeartbeatError = 0x8130;  ///< life guard / heartbeat consumer
inline constexpr std::uint16_t kRecoveredFromBusOff = 0x8140;
inline constexpr std::uint16_t kFollowingError = 0x8611;
inline constexpr std::uint16_t kExternalError = 0x9000;
}  // namespace emcy_code

/// Error register (0x1001) bits.
namespace error_register {
inline constexpr std::uint8_t kGeneric = 1U << 0;
inline constexpr std::uint8_t kCurrent = 1U << 1;
inline constexpr std::uint8_t kVoltage = 1U << 2;
inline constexpr std::uint8_t kTemperature = 1U << 3;
inline constexpr std::uint8_t kCommunication = 1U << 4;
inline constexpr std::uint8_t kDeviceProfile = 1U << 5;
inline constexpr std::uint8_t kManufacturer = 1U << 7;
}  // namespace error_register

}  // namespace softgrasp::canopen
