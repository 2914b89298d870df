#include "softgrasp/canopen/protocol.hpp"

namespace softgrasp::canopen {

std::string_view to_string(SdoAbort code) noexcept {
  switch (code) {
    case SdoAbort::kToggleBitNotAlternated:
      return "toggle bit not alternated";
    case SdoAbort::kTimedOut:
      return "SDO protocol timed out";
    case SdoAbort::kInvalidCommandSpecifier:
      return "client/server command specifier not valid or unknown";
    case SdoAbort::kOutOfMemory:
      return "out of memory";
    case SdoAbort::kUnsupportedAccess:
      return "unsupported access to an object";
    case SdoAbort::kReadOfWriteOnly:
      return "attempt to read a write only object";
    case SdoAbort::kWriteOfReadOnly:
      return "attempt to write a read only object";
    case SdoAbort::kObjectDoesNotExist:
      return "object does not exist in the object dictionary";
    case SdoAbort::kCannotBeMapped:
      return "object cannot be mapped to the PDO";
    case SdoAbort::kPdoLengthExceeded:
      return "the number and length of the objects to be mapped would exceed PDO length";
    case SdoAbort::kParameterIncompatibility:
      return "general parameter incompatibility reason";
    case SdoAbort::kHardwareError:
      return "access failed due to a hardware error";
    case SdoAbort::kLengthMismatch:
      return "data type does not match, length of service parameter does not match";
    case SdoAbort::kLengthTooHigh:
      return "data type does not match, length of service parameter too high";
    case SdoAbort::kLengthTooLow:
      return "data type does not match, length of service parameter too low";
    case SdoAbort::kSubIndexDoesNotExist:
      return "sub-index does not exist";
    case SdoAbort::kValueRangeExceeded:
      return "value range of parameter exceeded";
    case SdoAbort::kValueTooHigh:
      return "value of parameter written too high";
    case SdoAbort::kValueTooLow:
      return "value of parameter written too low";
    case SdoAbort::kGeneralError:
      return "general error";
    case SdoAbort::kCannotStore:
      return "data cannot be transferred or stored to the application";
    case SdoAbort::kCannotStoreLocalControl:
      return "data cannot be transferred or stored to the application because of local control";
    case SdoAbort::kCannotStoreDeviceState:
      return "data cannot be transferred or stored to the application because of the present device state";
  }
  return "unknown abort code";
}

DriveState decode_statusword(std::uint16_t statusword) noexcept {
  // CiA 402 table 31: bits 0-3, 5 and 6 (mask 0x6F) or without bit 5 (0x4F).
  switch (statusword & 0x4FU) {
    case 0x00:
      return DriveState::kNotReadyToSwitchOn;
    case 0x40:
      return DriveState::kSwitchOnDisabled;
    case 0x0F:
      return DriveState::kFaultReactionActive;
    case 0x08:
      return DriveState::kFault;
    default:
      break;
  }
  switch (statusword & 0x6FU) {
    case 0x21:
      return DriveState::kReadyToSwitchOn;
    case 0x23:
      return DriveState::kSwitchedOn;
    case 0x27:
      return DriveState::kOperationEnabled;
    case 0x07:
      return DriveState::kQuickStopActive;
    default:
      break;
  }
  // Not a state of the table (a drive in transition or a broken one):
  // reported as not ready, which the master treats as "not enabled".
  return DriveState::kNotReadyToSwitchOn;
}

std::string_view to_string(DriveState state) noexcept {
  switch (state) {
    case DriveState::kNotReadyToSwitchOn:
      return "not ready to switch on";
    case DriveState::kSwitchOnDisabled:
      return "switch on disabled";
    case DriveState::kReadyToSwitchOn:
      return "ready to switch on";
    case DriveState::kSwitchedOn:
      return "switched on";
    case DriveState::kOperationEnabled:
      return "operation enabled";
    case DriveState::kQuickStopActive:
      return "quick stop active";
    case DriveState::kFaultReactionActive:
      return "fault reaction active";
    case DriveState::kFault:
      return "fault";
  }
  return "unknown";
}

}  // namespace softgrasp::canopen
