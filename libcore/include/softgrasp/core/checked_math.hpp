#pragma once
// Overflow-checked arithmetic for sizes computed from file headers (PCD
// SIZE × COUNT, PLY element sizes, reservations): a header value that would
// wrap around is reported, never used.

#include <concepts>
#include <optional>

namespace softgrasp::core {

/// a + b, or nullopt if it does not fit in T.
template <std::integral T>
[[nodiscard]] constexpr std::optional<T> checked_add(T a, T b) noexcept {
  T out{};
  if (__builtin_add_overflow(a, b, &out)) return std::nullopt;
  return out;
}

/// a × b, or nullopt if it does not fit in T.
template <std::integral T>
[[nodiscard]] constexpr std::optional<T> checked_mul(T a, T b) noexcept {
  T out{};
  if (__builtin_mul_overflow(a, b, &out)) return std::nullopt;
  return out;
}

}  // namespace softgrasp::core
