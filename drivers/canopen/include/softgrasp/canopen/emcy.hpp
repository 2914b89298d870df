#pragma once
// The EMCY consumer (CiA 301 §7.2.7): an emergency frame (0x080 + node,
// 8 bytes: error code LE, error register 0x1001, 5 manufacturer bytes)
// decoded, classified and described.
//
// describe() names the codes the arm's drives send (CiA 301 and CiA 402,
// e.g. "0x8611 following error", "0x2310 continuous over-current"); any
// other code is described by its class, from its high byte where CiA 301
// table 21 has a sub-class ("0x23xx current, device output side"), else by
// its high nibble ("0x7xxx additional modules"). Code 0x0000 is the error
// reset: the node has no error left (EmcyCategory::kErrorReset).
//
// Real-time contract: nothing allocates or throws; format_emcy writes into
// the caller's buffer.

#include <array>
#include <cstdint>
#include <span>
#include <string_view>

#include "softgrasp/can/can_frame.hpp"
#include "softgrasp/canopen/protocol.hpp"

namespace softgrasp::canopen {

enum class EmcyCategory : std::uint8_t {
  kErrorReset = 0,       ///< 0x00xx
  kGeneric,              ///< 0x10xx
  kCurrent,              ///< 0x2xxx
  kVoltage,              ///< 0x3xxx
  kTemperature,          ///< 0x4xxx
  kDeviceHardware,       ///< 0x5xxx
  kDeviceSoftware,       ///< 0x6xxx
  kAdditionalModules,    ///< 0x7xxx (CiA 402: motor, sensors)
  kMonitoring,           ///< 0x80xx, 0x83xx-0x8Fxx (CiA 402: 0x86xx control, e.g. following error)
  kCommunication,        ///< 0x81xx
  kProtocol,             ///< 0x82xx
  kExternal,             ///< 0x9xxx
  kAdditionalFunctions,  ///< 0xF0xx
  kDeviceSpecific,       ///< 0xFFxx
  kUnknown,              ///< a class table 21 does not have
};

[[nodiscard]] std::string_view to_string(EmcyCategory category) noexcept;

struct EmcyMessage {
  NodeId node = 0;
  std::uint16_t error_code = 0;
  std::uint8_t error_register = 0;  ///< 0x1001's bits (error_register::k*)
  std::array<std::uint8_t, 5> manufacturer{};
  std::int64_t time_ns = 0;  ///< the frame's receive time [ns]
};

/// True for an EMCY frame (0x081..0x0FF, at least 3 bytes); fills `out`.
bool decode_emcy(const can::CanFrame& frame, EmcyMessage& out) noexcept;
[[nodiscard]] EmcyCategory emcy_category(std::uint16_t error_code) noexcept;
/// "0x8611 following error"; for other codes their class ("0x23xx current, device output side").
[[nodiscard]] std::string_view describe_emcy(std::uint16_t error_code) noexcept;
[[nodiscard]] constexpr bool is_error_reset(const EmcyMessage& message) noexcept {
  return message.error_code == emcy_code::kNoError;
}
/// "node 3: EMCY 0x2311 (0x23xx current, device output side), error register 0x03",
/// truncated to the buffer; the returned view points into it.
std::string_view format_emcy(const EmcyMessage& message, std::span<char> buffer) noexcept;

}  // namespace softgrasp::canopen
