#pragma once
// How the closed loop's controller model follows the world, as a choice
// with its names: a header of its own so that the CLI's option structs can
// hold it without the closed loop.

#include <array>
#include <cstddef>
#include <optional>
#include <string_view>

#include "softgrasp/core/enum_names.hpp"

namespace softgrasp::sim {

/// How the controller's model follows the world.
enum class ControllerUpdate {
  /// Eq. 9 on its own model (the paper's update; default).
  kModelPropagation,
  /// The world's positions after each step (an oracle: a real controller
  /// cannot see inside the tissue).
  kWorldPositions,
};

/// The names of ControllerUpdate, in the enum's order: "model" (eq. 9), "world".
inline constexpr std::array<std::string_view, 2> kControllerUpdateNames{"model", "world"};
static_assert(kControllerUpdateNames.size() ==
              static_cast<std::size_t>(ControllerUpdate::kWorldPositions) + 1);

[[nodiscard]] constexpr std::string_view to_string(ControllerUpdate update) {
  return core::enum_name(kControllerUpdateNames, update);
}

/// The names above; nullopt for anything else.
[[nodiscard]] constexpr std::optional<ControllerUpdate> parse_controller_update(std::string_view name) {
  return core::enum_from_name<ControllerUpdate>(kControllerUpdateNames, name);
}

}  // namespace softgrasp::sim
