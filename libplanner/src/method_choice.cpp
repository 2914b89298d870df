#include "softgrasp/planner/method_choice.hpp"

#include <fmt/format.h>

#include "softgrasp/core/error.hpp"
#include "softgrasp/qp/group_selection.hpp"

namespace softgrasp::planner {

GraspMethod resolve_grasp_method(GraspMethod requested, int candidates, int arms,
                                 std::uint64_t max_enumeration) {
  const std::uint64_t subsets =
      qp::binomial(static_cast<std::uint64_t>(candidates), static_cast<std::uint64_t>(arms));
  if (requested == GraspMethod::kAutomatic) {
    return subsets <= max_enumeration ? GraspMethod::kExact : GraspMethod::kSparse;
  }
  if (requested == GraspMethod::kExact && subsets > max_enumeration) {
    throw core::InputError(fmt::format(
        "method exact: C({}, {}) = {} subsets exceeds the enumeration limit {} (use method sparse or paper)",
        candidates, arms, subsets, max_enumeration));
  }
  return requested;
}

}  // namespace softgrasp::planner
