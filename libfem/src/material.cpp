#include "softgrasp/fem/material.hpp"

#include <fmt/format.h>

#include <cmath>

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

std::string_view to_string(MaterialModel model) {
  switch (model) {
    case MaterialModel::kLinear:
      return "linear";
    case MaterialModel::kCorotational:
      return "corotational";
    case MaterialModel::kNeoHookean:
      return "neohookean";
  }
  return "unknown";
}

bool parse_material_model(std::string_view name, MaterialModel& out) {
  for (MaterialModel m : {MaterialModel::kLinear, MaterialModel::kCorotational, MaterialModel::kNeoHookean}) {
    if (name == to_string(m)) {
      out = m;
      return true;
    }
  }
  return false;
}

}  // namespace softgrasp::fem
