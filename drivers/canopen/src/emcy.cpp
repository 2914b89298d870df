#include "softgrasp/canopen/emcy.hpp"

#include <algorithm>
#include <cstdio>

#include "little_endian.hpp"

namespace softgrasp::canopen {

namespace {

struct Described {
  std::uint16_t code;
  std::string_view text;
};

// The codes the arm's drives are known to send (CiA 301 table 21, CiA 402 annex).
constexpr std::array kKnownCodes{
    Described{emcy_code::kNoError, "0x0000 error reset or no error"},
    Described{emcy_code::kGeneric, "0x1000 generic error"},
    Described{emcy_code::kContinuousOverCurrent, "0x2310 continuous over-current"},
    Described{emcy_code::kDcLinkOverVoltage, "0x3210 DC link over-voltage"},
    Described{emcy_code::kDcLinkUnderVoltage, "0x3220 DC link under-voltage"},
    Described{emcy_code::kDriveTemperature, "0x4310 excess temperature of the drive"},
    Described{emcy_code::kMotorBlocked, "0x7121 motor blocked"},
    Described{emcy_code::kEncoderBroken, "0x7305 incremental sensor 1 fault"},
    Described{emcy_code::kCanOverrun, "0x8110 CAN overrun (objects lost)"},
    Described{emcy_code::kCanErrorPassive, "0x8120 CAN in error passive mode"},
    Described{emcy_code::kHeartbeatError, "0x8130 life guard or heartbeat error"},
    Described{emcy_code::kRecoveredFromBusOff, "0x8140 recovered from bus off"},
    Described{0x8150, "0x8150 CAN-ID collision"},
    Described{0x8210, "0x8210 PDO not processed due to length error"},
    Described{0x8220, "0x8220 PDO length exceeded"},
    Described{0x8240, "0x8240 unexpected SYNC data length"},
    Described{0x8250, "0x8250 RPDO timeout"},
    Described{emcy_code::kFollowingError, "0x8611 following error"},
    Described{emcy_code::kExternalError, "0x9000 external error"},
};

// Table 21's sub-classes, by the code's high byte.
constexpr std::array kByHighByte{
    Described{0x00, "0x00xx error reset or no error"},
    Described{0x10, "0x10xx generic error"},
    Described{0x20, "0x20xx current, generic"},
    Described{0x21, "0x21xx current, device input side"},
    Described{0x22, "0x22xx current inside the device"},
    Described{0x23, "0x23xx current, device output side"},
    Described{0x30, "0x30xx voltage, generic"},
    Described{0x31, "0x31xx mains voltage"},
    Described{0x32, "0x32xx voltage inside the device"},
    Described{0x33, "0x33xx output voltage"},
    Described{0x40, "0x40xx temperature, generic"},
    Described{0x41, "0x41xx ambient temperature"},
    Described{0x42, "0x42xx device temperature"},
    Described{0x50, "0x50xx device hardware"},
    Described{0x60, "0x60xx device software, generic"},
    Described{0x61, "0x61xx internal software"},
    Described{0x62, "0x62xx user software"},
    Described{0x63, "0x63xx data set"},
    Described{0x70, "0x70xx additional modules"},
    Described{0x80, "0x80xx monitoring, generic"},
    Described{0x81, "0x81xx communication"},
    Described{0x82, "0x82xx protocol error"},
    Described{0x90, "0x90xx external error"},
    Described{0xF0, "0xF0xx additional functions"},
    Described{0xFF, "0xFFxx device specific"},
};

// The classes, by the high nibble, for high bytes table 21 does not list.
constexpr std::array<std::string_view, 16> kByHighNibble{
    "unknown error code class",  // 0x0x other than 0x00
    "unknown error code class",  // 0x1x other than 0x10
    "0x2xxx current",           "0x3xxx voltage",           "0x4xxx temperature",
    "0x5xxx device hardware",   "0x6xxx device software",   "0x7xxx additional modules",
    "0x8xxx monitoring",        "0x9xxx external error",    "unknown error code class",
    "unknown error code class", "unknown error code class", "unknown error code class",
    "unknown error code class", "unknown error code class",
};

}  // namespace

std::string_view to_string(EmcyCategory category) noexcept {
  switch (category) {
    case EmcyCategory::kErrorReset:
      return "error reset";
    case EmcyCategory::kGeneric:
      return "generic";
    case EmcyCategory::kCurrent:
      return "current";
    case EmcyCategory::kVoltage:
      return "voltage";
    case EmcyCategory::kTemperature:
      return "temperature";
    case EmcyCategory::kDeviceHardware:
      return "device hardware";
    case EmcyCategory::kDeviceSoftware:
      return "device software";
    case EmcyCategory::kAdditionalModules:
      return "additional modules";
    case EmcyCategory::kMonitoring:
      return "monitoring";
    case EmcyCategory::kCommunication:
      return "communication";
    case EmcyCategory::kProtocol:
      return "protocol";
    case EmcyCategory::kExternal:
      return "external";
    case EmcyCategory::kAdditionalFunctions:
      return "additional functions";
    case EmcyCategory::kDeviceSpecific:
      return "device specific";
    case EmcyCategory::kUnknown:
      break;
  }
  return "unknown";
}

bool decode_emcy(const can::CanFrame& frame, EmcyMessage& out) noexcept {
  if (frame.kind != can::FrameKind::kData || frame.extended || frame.dlc < 3) return false;
  if (frame.id <= cob::kEmcyBase || frame.id > cob::kEmcyBase + kMaxNodeId) return false;
  out.node = static_cast<NodeId>(frame.id - cob::kEmcyBase);
  out.error_code = static_cast<std::uint16_t>(detail::load_le(&frame.data[0], 2));
  out.error_register = frame.data[2];
  for (std::size_t i = 0; i < out.manufacturer.size(); ++i) out.manufacturer[i] = frame.data[3 + i];
  out.time_ns = frame.time_ns;
  return true;
}

EmcyCategory emcy_category(std::uint16_t error_code) noexcept {
  const unsigned high = error_code >> 8;
  switch (high) {
    case 0x00:
      return EmcyCategory::kErrorReset;
    case 0x10:
      return EmcyCategory::kGeneric;
    case 0x81:
      return EmcyCategory::kCommunication;
    case 0x82:
      return EmcyCategory::kProtocol;
    case 0xF0:
      return EmcyCategory::kAdditionalFunctions;
    case 0xFF:
      return EmcyCategory::kDeviceSpecific;
    default:
      break;
  }
  switch (high >> 4) {
    case 0x2:
      return EmcyCategory::kCurrent;
    case 0x3:
      return EmcyCategory::kVoltage;
    case 0x4:
      return EmcyCategory::kTemperature;
    case 0x5:
      return EmcyCategory::kDeviceHardware;
    case 0x6:
      return EmcyCategory::kDeviceSoftware;
    case 0x7:
      return EmcyCategory::kAdditionalModules;
    case 0x8:
      return EmcyCategory::kMonitoring;
    case 0x9:
      return EmcyCategory::kExternal;
    default:
      break;
  }
  return EmcyCategory::kUnknown;
}

std::string_view describe_emcy(std::uint16_t error_code) noexcept {
  for (const Described& known : kKnownCodes) {
    if (known.code == error_code) return known.text;
  }
  const unsigned high = error_code >> 8;
  for (const Described& sub_class : kByHighByte) {
    if (sub_class.code == high) return sub_class.text;
  }
  return kByHighNibble[high >> 4];
}

std::string_view format_emcy(const EmcyMessage& message, std::span<char> buffer) noexcept {
  if (buffer.empty()) return {};
  const std::string_view text = describe_emcy(message.error_code);
  const int n = std::snprintf(
      buffer.data(), buffer.size(), "node %u: EMCY 0x%04X (%.*s), error register 0x%02X",
      static_cast<unsigned>(message.node), static_cast<unsigned>(message.error_code),
      static_cast<int>(text.size()), text.data(), static_cast<unsigned>(message.error_register));
  if (n < 0) return {};
  return {buffer.data(), std::min(static_cast<std::size_t>(n), buffer.size() - 1)};
}

}  // namespace softgrasp::canopen
