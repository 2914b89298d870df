#include "libfem/material.hpp"

namespace softgrasp::fem {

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
