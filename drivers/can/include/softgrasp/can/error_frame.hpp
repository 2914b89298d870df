#pragma once
// SocketCAN's error frames, as the controller reports its state in them.
//
// An error frame (FrameKind::kError) carries SocketCAN's encoding unchanged:
// `id` is a set of error classes, `data` their details (the layout of
// <linux/can/error.h>; the constants below are its values, checked against
// it in error_frame.cpp, so this header does not pull the kernel headers).
// bus_state_after() is the one decoder of the state changes they announce,
// used by the SocketCAN channel (and by anything that reads a trace).

#include <cstdint>

#include "softgrasp/can/can_channel.hpp"
#include "softgrasp/can/can_frame.hpp"

namespace softgrasp::can {

/// Error classes: the bits of an error frame's `id` (CAN_ERR_* of <linux/can/error.h>).
namespace error_class {
inline constexpr std::uint32_t kTxTimeout = 0x001U;        ///< CAN_ERR_TX_TIMEOUT
inline constexpr std::uint32_t kLostArbitration = 0x002U;  ///< CAN_ERR_LOSTARB, data[0]
inline constexpr std::uint32_t kController = 0x004U;       ///< CAN_ERR_CRTL, data[1]
inline constexpr std::uint32_t kProtocol = 0x008U;         ///< CAN_ERR_PROT, data[2..3]
inline constexpr std::uint32_t kTransceiver = 0x010U;      ///< CAN_ERR_TRX, data[4]
inline constexpr std::uint32_t kNoAck = 0x020U;            ///< CAN_ERR_ACK
inline constexpr std::uint32_t kBusOff = 0x040U;           ///< CAN_ERR_BUSOFF
inline constexpr std::uint32_t kBusError = 0x080U;         ///< CAN_ERR_BUSERROR (may flood)
inline constexpr std::uint32_t kRestarted = 0x100U;        ///< CAN_ERR_RESTARTED
inline constexpr std::uint32_t kCounters = 0x200U;         ///< CAN_ERR_CNT, data[6] (tx), data[7] (rx)
inline constexpr std::uint32_t kAll = 0x1FFFFFFFU;         ///< CAN_ERR_MASK
}  // namespace error_class

/// Controller problems: the bits of data[1] of a kController error frame (CAN_ERR_CRTL_*).
namespace controller_error {
inline constexpr std::uint8_t kRxOverflow = 0x01U;
inline constexpr std::uint8_t kTxOverflow = 0x02U;
inline constexpr std::uint8_t kRxWarning = 0x04U;
inline constexpr std::uint8_t kTxWarning = 0x08U;
inline constexpr std::uint8_t kRxPassive = 0x10U;
inline constexpr std::uint8_t kTxPassive = 0x20U;
inline constexpr std::uint8_t kActive = 0x40U;  ///< back to error-active
}  // namespace controller_error

/// The controller state after `frame`, starting from `before`:
///  - kRestarted: kErrorActive (the controller left bus-off), then the rest
///    of the frame applies;
///  - kController with a passive bit: kErrorPassive; else a warning bit:
///    kErrorWarning; else kActive: kErrorActive (the kernel reports a drop
///    to a lower state with the bits of the new state); overflow bits alone
///    change nothing;
///  - kBusOff: kBusOff (last: it wins over anything else in the frame).
/// Data and remote frames, and error classes that announce no state, return `before`.
[[nodiscard]] BusState bus_state_after(const CanFrame& frame, BusState before) noexcept;

/// An error frame of the given classes and controller detail (data[1]), dlc 8,
/// as the kernel builds them (tests, the virtual bus).
[[nodiscard]] CanFrame make_error_frame(std::uint32_t classes, std::uint8_t controller = 0) noexcept;

}  // namespace softgrasp::can
