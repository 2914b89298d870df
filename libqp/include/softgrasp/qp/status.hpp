#pragma once
// Outcome of a QP solve or a group selection. Errors on the hot path are
// values (ARCHITECTURE.md): every solve returns one of these, never throws.

#include <cstdint>
#include <string_view>

namespace softgrasp::qp {

enum class Status : std::uint8_t {
  solved,             ///< KKT residuals within eps_abs + eps_rel * scale.
  solved_inaccurate,  ///< Converged, but residuals only within eps_inaccurate.
  primal_infeasible,  ///< No x satisfies the constraints; y holds a Farkas certificate.
  dual_infeasible,    ///< Objective unbounded below; x holds a recession direction.
  max_iterations,     ///< Settings::max_iterations reached first.
  time_limit,         ///< Settings::time_limit reached first.
  invalid_input,      ///< NaN/Inf in data, l > u, wrong dimension, Q not PSD, not set up.
  numerical_error,    ///< Terminated but residuals exceed even eps_inaccurate.
};

/// Stable lower-case name ("solved", "primal_infeasible", ...); never allocates.
[[nodiscard]] std::string_view to_string(Status status) noexcept;

/// True for solved and solved_inaccurate.
[[nodiscard]] constexpr bool is_solved(Status status) noexcept {
  return status == Status::solved || status == Status::solved_inaccurate;
}

}  // namespace softgrasp::qp
