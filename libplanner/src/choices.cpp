#include "softgrasp/planner/choices.hpp"

#include <cstddef>

#include "softgrasp/core/enum_names.hpp"

namespace softgrasp::planner {

static_assert(kGraspMethodNames.size() == static_cast<std::size_t>(GraspMethod::kDistance) + 1);
static_assert(kLinearisationNames.size() == static_cast<std::size_t>(Linearisation::kSecant) + 1);

std::string_view to_string(GraspMethod method) { return core::enum_name(kGraspMethodNames, method); }

std::optional<GraspMethod> parse_grasp_method(std::string_view name) {
  if (name == "automatic") return GraspMethod::kAutomatic;
  return core::enum_from_name<GraspMethod>(kGraspMethodNames, name);
}

std::string_view to_string(Linearisation linearisation) {
  return core::enum_name(kLinearisationNames, linearisation);
}

std::optional<Linearisation> parse_linearisation(std::string_view name) {
  return core::enum_from_name<Linearisation>(kLinearisationNames, name);
}

}  // namespace softgrasp::planner
