#include "softgrasp/fem/material.hpp"

#include <fmt/format.h>

#include <cmath>
#include <cstddef>

#include "softgrasp/core/enum_names.hpp"
#include "softgrasp/core/error.hpp"

namespace softgrasp::fem {

void validate_material(const MaterialParams& material) {
  if (!(material.young_modulus > 0.0) || !std::isfinite(material.young_modulus)) {
    throw core::InputError(fmt::format("material: young_modulus must be a finite number > 0 Pa, got {}",
                                       material.young_modulus));
  }
  if (!(material.poisson_ratio > -1.0 && material.poisson_ratio < 0.5)) {
    throw core::InputError(
        fmt::format("material: poisson_ratio must be in (-1, 0.5), got {}", material.poisson_ratio));
  }
  if (!(material.density > 0.0) || !std::isfinite(material.density)) {
    throw core::InputError(
        fmt::format("material: density must be a finite number > 0 kg/m^3, got {}", material.density));
  }
}

static_assert(kMaterialModelNames.size() == static_cast<std::size_t>(MaterialModel::kNeoHookean) + 1);

std::string_view to_string(MaterialModel model) { return core::enum_name(kMaterialModelNames, model); }

std::optional<MaterialModel> parse_material_model(std::string_view name) {
  return core::enum_from_name<MaterialModel>(kMaterialModelNames, name);
}

}  // namespace softgrasp::fem
