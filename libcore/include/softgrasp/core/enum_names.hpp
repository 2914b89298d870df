#pragma once
// An enum's user-visible names as an array indexed by the enum's value
// (names[i] names the value i), and the two look-ups every choice needs.
// The arrays live beside their enums (planner/choices.hpp,
// fem/material.hpp, ...) so that messages can list them.

#include <array>
#include <cstddef>
#include <optional>
#include <string_view>

namespace softgrasp::core {

/// The name of `value`, or "unknown" for a value outside the array.
template <typename E, std::size_t N>
[[nodiscard]] constexpr std::string_view enum_name(const std::array<std::string_view, N>& names, E value) {
  const auto i = static_cast<std::size_t>(value);
  return i < N ? names[i] : std::string_view("unknown");
}

/// The value named `name`; nullopt if no name matches.
template <typename E, std::size_t N>
[[nodiscard]] constexpr std::optional<E> enum_from_name(const std::array<std::string_view, N>& names,
                                                        std::string_view name) {
  for (std::size_t i = 0; i < N; ++i) {
    if (names[i] == name) return static_cast<E>(i);
  }
  return std::nullopt;
}

}  // namespace softgrasp::core
