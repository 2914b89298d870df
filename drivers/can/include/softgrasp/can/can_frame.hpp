#pragma once
// One classic CAN frame, as the bus carries it.
//
// The bytes are SocketCAN's: `id` and `data` hold exactly what `struct
// can_frame` holds (without the EFF/RTR/ERR flag bits, which are `kind` and
// `extended` here), so a frame written by the virtual bus and one read from a
// SocketCAN socket compare equal, and a trace of either decodes the same way.
// Error frames keep SocketCAN's encoding: `id` is the error class
// (CAN_ERR_BUSOFF, CAN_ERR_CRTL, ...; <linux/can/error.h>) and `data` its
// details.
//
// Plain aggregate, trivially copyable: it crosses the real-time path by value.

#include <array>
#include <cstdint>

namespace softgrasp::can {

enum class FrameKind : std::uint8_t {
  kData = 0,
  kRemote = 1,  ///< remote transmission request (no data; dlc is the requested length)
  kError = 2,   ///< an error frame from the controller (SocketCAN's CAN_ERR_FLAG)
};

struct CanFrame {
  static constexpr std::uint32_t kStandardIdMask = 0x7FFU;       ///< 11-bit identifier
  static constexpr std::uint32_t kExtendedIdMask = 0x1FFFFFFFU;  ///< 29-bit identifier
  static constexpr std::uint8_t kMaxDataLength = 8;

  /// Identifier (11 bits, or 29 when `extended`); for kError the error class bits.
  std::uint32_t id = 0;
  /// Data length code, 0..8 (classic CAN).
  std::uint8_t dlc = 0;
  FrameKind kind = FrameKind::kData;
  /// 29-bit identifier (CAN 2.0B).
  bool extended = false;
  std::uint8_t reserved = 0;
  /// Payload; bytes past `dlc` are zero.
  std::array<std::uint8_t, kMaxDataLength> data{};
  /// When the frame was on the bus, CLOCK_MONOTONIC [ns]: the receive time
  /// (kernel timestamp on SocketCAN, the bus clock on the virtual bus), or
  /// the send time in a trace; 0 if unknown.
  std::int64_t time_ns = 0;
};

/// A data frame with a standard identifier and the given payload (at most 8 bytes).
[[nodiscard]] CanFrame make_frame(std::uint32_t id, std::initializer_list<std::uint8_t> bytes) noexcept;

/// True if id, dlc, kind and the first dlc bytes are equal (the time stamp is not compared).
[[nodiscard]] bool same_bytes(const CanFrame& a, const CanFrame& b) noexcept;

/// True if the identifier fits its format and dlc <= 8.
[[nodiscard]] bool is_well_formed(const CanFrame& frame) noexcept;

}  // namespace softgrasp::can
