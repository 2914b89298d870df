#pragma once
// Per-tetrahedron kinematics and the three material laws: internal nodal
// forces and tangent stiffness of one 4-node (constant-strain) tetrahedron.
// docs/fem.md derives every formula used here.
//
// Notation: rest positions X_a, current positions x_a (a = 0..3, m);
// g_a = ∇N_a (1/m), the rest-configuration gradients of the linear shape
// functions (Σ_a g_a = 0); V the rest volume (m^3). Deformation gradient
// F = Σ_a x_a g_aᵀ. Internal force on node a: f_a = V P g_a with P the first
// Piola–Kirchhoff stress (Pa); the residual of a static problem is
// f_ext − f_int. Element tangent K_ab = ∂f_a/∂x_b (3×3 blocks, N/m); the
// 12×12 element matrices use DOF order 3a + i.
//
// Everything here is header-inline and allocation-free so that the assembly
// loop can inline it; only the SVD fallback of the polar decomposition is
// out of line.

#include <Eigen/Core>
#include <Eigen/Geometry>  // cross(): defined here, not in Eigen/Core
#include <Eigen/LU>
#include <cmath>
#include <limits>

#include "softgrasp/fem/material.hpp"

namespace softgrasp::fem {

using Matrix34d = Eigen::Matrix<double, 3, 4>;
using Matrix12d = Eigen::Matrix<double, 12, 12>;

/// Rest data of one tetrahedron (immutable, computed once).
struct TetRestData {
  /// Shape-function gradients g_a at rest, column a for node a (1/m).
  Matrix34d grad = Matrix34d::Zero();
  /// Rest volume V (m^3); positive for a positively oriented tetrahedron.
  double volume = 0.0;
};

/// Rest data from the four rest positions (columns of X, m). The volume is
/// signed: ≤ 0 means a degenerate or inverted rest element (the caller
/// rejects it).
[[nodiscard]] TetRestData compute_rest_data(const Matrix34d& X);

/// Lamé parameters λ, μ (Pa) of the linear and corotational laws.
struct LameParameters {
  double lambda = 0.0;
  double mu = 0.0;
};
[[nodiscard]] inline LameParameters lame_parameters(const MaterialParams& m) {
  return {m.lame_lambda(), m.shear_modulus()};
}

/// Constants of W = C10 (Ī1 − 3) + (J − 1)² / D1 (Abaqus/CalculiX
/// *HYPERELASTIC, NEO HOOKE): C10 = μ/2 (Pa), D1 = 2/κ (1/Pa).
struct NeoHookeanConstants {
  double c10 = 0.0;
  double d1 = 0.0;
};
[[nodiscard]] inline NeoHookeanConstants neo_hookean_constants(const MaterialParams& m) {
  return {0.5 * m.shear_modulus(), 2.0 / m.bulk_modulus()};
}

/// F = Σ_a x_a g_aᵀ.
[[nodiscard]] inline Eigen::Matrix3d deformation_gradient(const TetRestData& rest, const Matrix34d& x) {
  return x * rest.grad.transpose();
}

/// Rotation closest to F by SVD, F = U Σ Vᵀ, R = U diag(1, 1, det(U Vᵀ)) Vᵀ:
/// always a proper rotation, also for inverted (det F ≤ 0) or singular F.
[[nodiscard]] Eigen::Matrix3d rotation_by_svd(const Eigen::Matrix3d& F);

/// Rotation R of the polar decomposition F = R U (U symmetric positive
/// definite) for det F > 0, by Higham's scaled Newton iteration
/// X ← ½ (ζ X + ζ⁻¹ X⁻ᵀ), ζ = |det X|^(-1/3), to machine precision; falls back
/// to rotation_by_svd() (closest proper rotation, a reflection removed) when
/// det F ≤ 0 or the iteration does not converge.
[[nodiscard]] inline Eigen::Matrix3d polar_rotation(const Eigen::Matrix3d& F) {
  const double scale = F.cwiseAbs().maxCoeff();
  if (!(scale > 0.0) || !std::isfinite(scale)) return rotation_by_svd(F);
  Eigen::Matrix3d X = (1.0 / scale) * F;
  for (int it = 0; it < 30; ++it) {
    // X⁻ᵀ = cof(X) / det(X).
    Eigen::Matrix3d cof;
    cof.col(0) = X.col(1).cross(X.col(2));
    cof.col(1) = X.col(2).cross(X.col(0));
    cof.col(2) = X.col(0).cross(X.col(1));
    const double det = X.col(0).dot(cof.col(0));
    if (!(det > 1e-12)) return rotation_by_svd(F);
    const double zeta = std::abs(det - 1.0) > 1e-3 ? std::cbrt(1.0 / det) : 1.0;
    const Eigen::Matrix3d next = (0.5 * zeta) * X + (0.5 / (zeta * det)) * cof;
    const double change = (next - X).cwiseAbs().maxCoeff();
    X = next;
    // Quadratic convergence: an update of size δ leaves an error ~δ²/2, so
    // after δ < 1e-8 the iterate is orthogonal to ~5e-17.
    if (change < 1e-8) return X;
  }
  return rotation_by_svd(F);
}

/// Linear elastic stress σ = λ tr(ε) I + 2 μ ε for the small strain ε (Pa).
[[nodiscard]] inline Eigen::Matrix3d linear_stress(const Eigen::Matrix3d& strain, const LameParameters& p) {
  return p.lambda * strain.trace() * Eigen::Matrix3d::Identity() + 2.0 * p.mu * strain;
}

/// Small-strain linear elasticity: ε = sym(F) − I, f_a = V σ g_a; the tangent
/// K0 is constant (K0_ab = V (λ g_a g_bᵀ + μ g_b g_aᵀ + μ (g_a·g_b) I)).
/// `f` gets one column per node (N); `K` (optional) the 12×12 tangent;
/// `energy` (optional) V (μ ε:ε + λ/2 tr(ε)²) (J).
inline void linear_element(const TetRestData& rest, const Matrix34d& x, const LameParameters& p, Matrix34d& f,
                           Matrix12d* K, double* energy = nullptr) {
  const Eigen::Matrix3d F = deformation_gradient(rest, x);
  const Eigen::Matrix3d strain = 0.5 * (F + F.transpose()) - Eigen::Matrix3d::Identity();
  if (energy != nullptr) {
    *energy = rest.volume * (p.mu * strain.squaredNorm() + 0.5 * p.lambda * strain.trace() * strain.trace());
  }
  f.noalias() = (rest.volume * linear_stress(strain, p)) * rest.grad;
  if (K != nullptr) {
    for (int a = 0; a < 4; ++a) {
      for (int b = a; b < 4; ++b) {
        const Eigen::Vector3d ga = rest.grad.col(a);
        const Eigen::Vector3d gb = rest.grad.col(b);
        const Eigen::Matrix3d block =
            rest.volume * (p.lambda * ga * gb.transpose() + p.mu * gb * ga.transpose() +
                           p.mu * ga.dot(gb) * Eigen::Matrix3d::Identity());
        K->block<3, 3>(3 * a, 3 * b) = block;
        if (b != a) K->block<3, 3>(3 * b, 3 * a) = block.transpose();
      }
    }
  }
}

/// Which tangent the corotational element returns.
enum class CorotationalTangent {
  /// SOFA's R K0 Rᵀ: symmetric positive semi-definite, exact at rest and for
  /// rigid motions, without the ∂R/∂x term. The controller's model (W, J).
  kSofa,
  /// The exact Jacobian of f (the energy Hessian): R K0 Rᵀ plus the ∂R/∂x
  /// term (docs/fem.md). Symmetric, may be indefinite; used by the static
  /// solver for quadratic Newton convergence.
  kConsistent,
};

/// Corotational linear elasticity (SOFA's large-displacement tetrahedron):
/// R = polar_rotation(F); ε = sym(Rᵀ F) − I; f_a = V R σ(ε) g_a, which equals
/// R K0 (Rᵀ x − X) block-wise. Tangent (kSofa) K_ab = R K0_ab Rᵀ
/// = V (λ r_a r_bᵀ + μ r_b r_aᵀ + μ (g_a·g_b) I), r_a = R g_a, i.e. without the
/// ∂R/∂x term (see docs/fem.md); kConsistent adds it. Writes R to
/// `rotation`; `energy` (optional) gets V (μ ε:ε + λ/2 tr(ε)²) (J), of which f
/// is the exact gradient (the polar R makes the ∂R/∂x contribution to f vanish).
inline void corotational_element(const TetRestData& rest, const Matrix34d& x, const LameParameters& p,
                                 Eigen::Matrix3d& rotation, Matrix34d& f, Matrix12d* K,
                                 double* energy = nullptr,
                                 CorotationalTangent tangent = CorotationalTangent::kSofa) {
  const Eigen::Matrix3d F = deformation_gradient(rest, x);
  const Eigen::Matrix3d R = polar_rotation(F);
  rotation = R;
  const Eigen::Matrix3d RtF = R.transpose() * F;
  const Eigen::Matrix3d U = 0.5 * (RtF + RtF.transpose());
  const Eigen::Matrix3d strain = U - Eigen::Matrix3d::Identity();
  if (energy != nullptr) {
    *energy = rest.volume * (p.mu * strain.squaredNorm() + 0.5 * p.lambda * strain.trace() * strain.trace());
  }
  const Eigen::Matrix3d sigma = linear_stress(strain, p);
  f.noalias() = (rest.volume * (R * sigma)) * rest.grad;
  if (K != nullptr) {
    const Matrix34d r = R * rest.grad;
    for (int a = 0; a < 4; ++a) {
      for (int b = a; b < 4; ++b) {
        const Eigen::Vector3d ra = r.col(a);
        const Eigen::Vector3d rb = r.col(b);
        const Eigen::Matrix3d block =
            rest.volume * (p.lambda * ra * rb.transpose() + p.mu * rb * ra.transpose() +
                           p.mu * rest.grad.col(a).dot(rest.grad.col(b)) * Eigen::Matrix3d::Identity());
        K->block<3, 3>(3 * a, 3 * b) = block;
        if (b != a) K->block<3, 3>(3 * b, 3 * a) = block.transpose();
      }
    }
    if (tangent == CorotationalTangent::kConsistent) {
      // dR = R W, W = [ω]×, with (tr U I − U) ω = axial(Rᵀ dF − dFᵀ R); for
      // dF = e_k g_bᵀ the axial vector is g_b × (Rᵀ e_k). The force changes
      // by V R (W σ − μ (W U − U W)) g_a on top of R K0 Rᵀ.
      const Eigen::Matrix3d A = U.trace() * Eigen::Matrix3d::Identity() - U;
      const Eigen::Matrix3d A_inv = A.inverse();
      Matrix34d sg;  // σ g_a
      Matrix34d ug;  // U g_a
      sg.noalias() = sigma * rest.grad;
      ug.noalias() = U * rest.grad;
      for (int b = 0; b < 4; ++b) {
        for (int k = 0; k < 3; ++k) {
          const Eigen::Vector3d w = A_inv * rest.grad.col(b).cross(R.row(k).transpose());
          for (int a = 0; a < 4; ++a) {
            const Eigen::Vector3d ga = rest.grad.col(a);
            const Eigen::Vector3d d = w.cross(sg.col(a)) - p.mu * (w.cross(ug.col(a)) - U * w.cross(ga));
            K->block<3, 1>(3 * a, 3 * b + k) += rest.volume * (R * d);
          }
        }
      }
    }
  }
}

/// Strain energy of the corotational element at x (J): V (μ ε:ε + λ/2 tr(ε)²).
[[nodiscard]] inline double corotational_energy(const TetRestData& rest, const Matrix34d& x,
                                                const LameParameters& p) {
  const Eigen::Matrix3d F = deformation_gradient(rest, x);
  const Eigen::Matrix3d RtF = polar_rotation(F).transpose() * F;
  const Eigen::Matrix3d e = 0.5 * (RtF + RtF.transpose()) - Eigen::Matrix3d::Identity();
  return rest.volume * (p.mu * e.squaredNorm() + 0.5 * p.lambda * e.trace() * e.trace());
}

/// Neo-Hookean strain-energy density W(F) (J/m^3); +inf for det F ≤ 0.
[[nodiscard]] inline double neo_hookean_energy_density(const Eigen::Matrix3d& F,
                                                       const NeoHookeanConstants& c) {
  const double J = F.determinant();
  if (!(J > 0.0)) return std::numeric_limits<double>::infinity();
  const double i1bar = std::pow(J, -2.0 / 3.0) * F.squaredNorm();
  return c.c10 * (i1bar - 3.0) + (J - 1.0) * (J - 1.0) / c.d1;
}

/// First Piola–Kirchhoff stress P = ∂W/∂F (Pa), for det F > 0:
/// P = 2 C10 J^(-2/3) F + (−⅔ C10 J^(-2/3) I1 + (2/D1)(J² − J)) F⁻ᵀ.
[[nodiscard]] inline Eigen::Matrix3d neo_hookean_pk1(const Eigen::Matrix3d& F, const NeoHookeanConstants& c) {
  const double J = F.determinant();
  const Eigen::Matrix3d G = F.inverse().transpose();
  const double a = std::pow(J, -2.0 / 3.0);
  const double i1 = F.squaredNorm();
  return 2.0 * c.c10 * a * F + (-2.0 / 3.0 * c.c10 * a * i1 + 2.0 / c.d1 * (J * J - J)) * G;
}

/// Compressible Neo-Hookean element: f_a = V P g_a and the consistent tangent
/// K_ab = V [c1 (g_a·g_b) I + c2 (p_a q_bᵀ + q_a p_bᵀ) + c3 q_a q_bᵀ + c4 q_b q_aᵀ]
/// with p_a = F g_a, q_a = F⁻ᵀ g_a, c1 = 2 C10 J^(-2/3), c2 = −(4/3) C10 J^(-2/3),
/// c3 = (4/9) C10 J^(-2/3) I1 + (2/D1)(2J² − J), c4 = (2/3) C10 J^(-2/3) I1 −
/// (2/D1)(J² − J). Returns false, leaving f and K untouched, if the element is
/// inverted or degenerate (det F ≤ 0), where W is undefined. `energy`
/// (optional) gets V W (J).
inline bool neo_hookean_element(const TetRestData& rest, const Matrix34d& x, const NeoHookeanConstants& c,
                                double* energy, Matrix34d& f, Matrix12d* K) {
  const Eigen::Matrix3d F = deformation_gradient(rest, x);
  Eigen::Matrix3d cof;  // cofactor matrix: F⁻ᵀ = cof / J
  cof.col(0) = F.col(1).cross(F.col(2));
  cof.col(1) = F.col(2).cross(F.col(0));
  cof.col(2) = F.col(0).cross(F.col(1));
  const double J = F.col(0).dot(cof.col(0));
  if (!(J > 0.0)) return false;
  const Eigen::Matrix3d G = cof / J;
  const double a = std::pow(J, -2.0 / 3.0);
  const double i1 = F.squaredNorm();
  const double inv_d1 = 1.0 / c.d1;
  if (energy != nullptr) *energy = rest.volume * (c.c10 * (a * i1 - 3.0) + (J - 1.0) * (J - 1.0) * inv_d1);
  const Matrix34d pg = F * rest.grad;  // p_a
  const Matrix34d qg = G * rest.grad;  // q_a
  const double c_f = 2.0 * c.c10 * a;
  const double beta = -2.0 / 3.0 * c.c10 * a * i1 + 2.0 * inv_d1 * (J * J - J);
  f = rest.volume * (c_f * pg + beta * qg);
  if (K != nullptr) {
    const double v = rest.volume;
    const double c1 = v * 2.0 * c.c10 * a;
    const double c2 = v * (-4.0 / 3.0) * c.c10 * a;
    const double c3 = v * (4.0 / 9.0 * c.c10 * a * i1 + 2.0 * inv_d1 * (2.0 * J * J - J));
    const double c4 = v * (2.0 / 3.0 * c.c10 * a * i1 - 2.0 * inv_d1 * (J * J - J));
    for (int a_ = 0; a_ < 4; ++a_) {
      for (int b = a_; b < 4; ++b) {
        const Eigen::Vector3d pa = pg.col(a_);
        const Eigen::Vector3d pb = pg.col(b);
        const Eigen::Vector3d qa = qg.col(a_);
        const Eigen::Vector3d qb = qg.col(b);
        const Eigen::Matrix3d block =
            c1 * rest.grad.col(a_).dot(rest.grad.col(b)) * Eigen::Matrix3d::Identity() +
            c2 * (pa * qb.transpose() + qa * pb.transpose()) + c3 * qa * qb.transpose() +
            c4 * qb * qa.transpose();
        K->block<3, 3>(3 * a_, 3 * b) = block;
        if (b != a_) K->block<3, 3>(3 * b, 3 * a_) = block.transpose();
      }
    }
  }
  return true;
}

/// Cauchy stress σ (Pa) of the element at positions x, for any law:
/// linear σ(sym(F) − I); corotational R σ(sym(RᵀF) − I) Rᵀ; Neo-Hookean
/// P Fᵀ / J. Returns a NaN matrix for an inverted Neo-Hookean element.
[[nodiscard]] Eigen::Matrix3d cauchy_stress(const TetRestData& rest, const Matrix34d& x,
                                            const MaterialParams& m);

/// von Mises equivalent stress sqrt(3/2 s:s), s = dev(σ) (Pa).
[[nodiscard]] inline double von_mises(const Eigen::Matrix3d& sigma) {
  const Eigen::Matrix3d s = sigma - sigma.trace() / 3.0 * Eigen::Matrix3d::Identity();
  return std::sqrt(1.5 * s.squaredNorm());
}

}  // namespace softgrasp::fem
