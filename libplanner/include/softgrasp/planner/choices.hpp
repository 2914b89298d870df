#pragma once
// The planner's choices, each an enum with its one parse and to_string: the
// grasp-selection method and where W_fc is linearised. A header of its own
// so that the cell config and the CLI can hold and parse them without the
// rest of the planner. The names are what users write (cell config,
// command line, the DDS goal's method).

#include <array>
#include <optional>
#include <string_view>

namespace softgrasp::planner {

/// How grasp_selection.hpp chooses the grasp points (its header comment
/// describes each).
enum class GraspMethod { kAutomatic, kExact, kSparse, kPaper, kDistance };

/// The names of GraspMethod, in the enum's order.
inline constexpr std::array<std::string_view, 5> kGraspMethodNames{"auto", "exact", "sparse", "paper",
                                                                   "distance"};

/// "auto", "exact", "sparse", "paper", "distance".
[[nodiscard]] std::string_view to_string(GraspMethod method);
/// The names above (and "automatic" for kAutomatic); nullopt for anything else.
[[nodiscard]] std::optional<GraspMethod> parse_grasp_method(std::string_view name);

/// Where W_fc is linearised (docs/planner.md, "Linearisation").
enum class Linearisation {
  /// At rest, the paper's reading: one factorisation (≈ 2 ms on the liver).
  kRest,
  /// The secant ½ (W(rest) + W(x*)) to the configuration x* at the target,
  /// estimated from the target (target_configuration.hpp): a nonlinear
  /// solve and a second factorisation. Ranks grasps of large, rotating
  /// deformations (the thin tissue sheet) far better.
  kSecant,
};

/// The names of Linearisation, in the enum's order.
inline constexpr std::array<std::string_view, 2> kLinearisationNames{"rest", "secant"};

/// "rest", "secant".
[[nodiscard]] std::string_view to_string(Linearisation linearisation);
/// The names above; nullopt for anything else.
[[nodiscard]] std::optional<Linearisation> parse_linearisation(std::string_view name);

}  // namespace softgrasp::planner
