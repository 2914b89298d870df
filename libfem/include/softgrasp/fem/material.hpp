#pragma once
// Material laws and their parameters. Units: Pa, dimensionless, kg/m^3.

#include <array>
#include <optional>
#include <string_view>

#include "softgrasp/core/error.hpp"

namespace softgrasp::fem {

enum class MaterialModel {
  /// Small-strain linear elasticity: K constant, f_int = K u.
  kLinear,
  /// Corotational linear elasticity (SOFA's large-displacement tetrahedra):
  /// per-element rotation R from the polar decomposition of the deformation
  /// gradient, f_e = R K0_e (Rᵀ x_e − X_e), tangent R K0_e Rᵀ. The
  /// controller's model.
  kCorotational,
  /// Compressible Neo-Hookean in the Abaqus/CalculiX form
  /// W = C10 (Ī1 − 3) + (J − 1)² / D1, C10 = μ/2, D1 = 2/κ, with the consistent
  /// tangent. The ground truth of the simulator, and what CalculiX's
  /// *HYPERELASTIC, NEO HOOKE solves, so the two can be compared.
  kNeoHookean,
};

struct MaterialParams {
  MaterialModel model = MaterialModel::kCorotational;
  /// Young's modulus E (Pa), > 0.
  double young_modulus = 100e3;
  /// Poisson's ratio ν, in (-1, 0.5).
  double poisson_ratio = 0.3;
  /// Mass density (kg/m^3), > 0. Used for gravity loads.
  double density = 1000.0;

  /// Lamé's first parameter λ (Pa).
  [[nodiscard]] double lame_lambda() const {
    return young_modulus * poisson_ratio / ((1.0 + poisson_ratio) * (1.0 - 2.0 * poisson_ratio));
  }
  /// Shear modulus μ (Pa).
  [[nodiscard]] double shear_modulus() const { return young_modulus / (2.0 * (1.0 + poisson_ratio)); }
  /// Bulk modulus κ (Pa).
  [[nodiscard]] double bulk_modulus() const { return young_modulus / (3.0 * (1.0 - 2.0 * poisson_ratio)); }
};

/// Throws core::InputError unless E > 0, −1 < ν < 0.5 and density > 0 (all finite).
void validate_material(const MaterialParams& material);

/// A closed range of values a material file may give, with its unit for
/// messages ("" for none).
struct PlausibleRange {
  double min;
  double max;
  std::string_view unit;
  [[nodiscard]] constexpr bool contains(double v) const { return v >= min && v <= max; }
};

/// What a scene may give (the scene loader refuses anything else; the FE
/// model itself takes any value validate_material accepts). Wide enough for
/// every tissue and for the paper's 1 GPa validation solid, narrow enough
/// that stiffness, mass and their products stay far from overflow and
/// underflow (E = 1e305 Pa or 1e-300 Pa):
///  - Young's modulus: 1 Pa (softer than any tissue or hydrogel, ~10 Pa) to
///    1e12 Pa (diamond);
///  - Poisson's ratio: 0 to 0.4999 (nearly incompressible tissue; at 0.5 the
///    bulk modulus is infinite, and auxetic values are no tissue);
///  - density: 1 kg/m^3 (aerogel) to 1e5 kg/m^3 (four times osmium).
inline constexpr PlausibleRange kPlausibleYoungModulus{1.0, 1e12, "Pa"};
inline constexpr PlausibleRange kPlausiblePoissonRatio{0.0, 0.4999, ""};
inline constexpr PlausibleRange kPlausibleDensity{1.0, 1e5, "kg/m^3"};

/// The names of MaterialModel, in the enum's order.
inline constexpr std::array<std::string_view, 3> kMaterialModelNames{"linear", "corotational", "neohookean"};

/// "linear", "corotational", "neohookean".
[[nodiscard]] std::string_view to_string(MaterialModel model);
/// Parses the names above; nullopt for anything else.
[[nodiscard]] std::optional<MaterialModel> parse_material_model(std::string_view name);

}  // namespace softgrasp::fem
