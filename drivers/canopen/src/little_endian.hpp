#pragma once
// Little-endian loads and stores (CANopen's byte order, CiA 301 §7.1.2) on
// frame payloads and SDO buffers. Never allocate, never throw.

#include <cstddef>
#include <cstdint>

namespace softgrasp::canopen::detail {

/// The `size` bytes (1..4) at `bytes` as an unsigned little-endian value.
[[nodiscard]] inline std::uint32_t load_le(const std::uint8_t* bytes, std::size_t size) noexcept {
  std::uint32_t value = 0;
  for (std::size_t i = 0; i < size; ++i) value |= static_cast<std::uint32_t>(bytes[i]) << (8 * i);
  return value;
}

/// Writes the low `size` bytes (1..4) of `value` at `bytes`, little-endian.
inline void store_le(std::uint8_t* bytes, std::uint32_t value, std::size_t size) noexcept {
  for (std::size_t i = 0; i < size; ++i) bytes[i] = static_cast<std::uint8_t>(value >> (8 * i));
}

}  // namespace softgrasp::canopen::detail
