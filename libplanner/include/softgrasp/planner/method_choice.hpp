#pragma once
// Which selection method a request runs: `automatic` is decided by the
// problem's size, so whoever answers a request before planning (the
// daemon's goal reply) can name the method the plan will use.

#include <cstdint>

#include "softgrasp/planner/choices.hpp"

namespace softgrasp::planner {

/// The method select_grasps runs for `requested` on `candidates` candidates
/// and `arms` grasp points: automatic becomes exact if C(candidates, arms)
/// <= max_enumeration, else sparse; exact past that limit is a
/// core::InputError suggesting sparse or paper; any other method as given.
[[nodiscard]] GraspMethod resolve_grasp_method(GraspMethod requested, int candidates, int arms,
                                               std::uint64_t max_enumeration);

}  // namespace softgrasp::planner
