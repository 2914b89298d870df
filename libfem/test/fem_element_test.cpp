// Element-level checks of the three material laws: kinematics, polar
// decomposition, rigid-motion invariance, force = ∂energy/∂x and the
// Neo-Hookean consistent tangent against finite differences.

#include <gtest/gtest.h>

#include <random>

#include "fem_test_util.hpp"
#include "softgrasp/fem/element_kernels.hpp"

namespace softgrasp::fem {
namespace {

constexpr double kE = 100e3;
constexpr double kNu = 0.3;

MaterialParams material(MaterialModel m) {
  MaterialParams p;
  p.model = m;
  p.young_modulus = kE;
  p.poisson_ratio = kNu;
  return p;
}

Matrix34d deform(const Matrix34d& X, const Eigen::Matrix3d& F, const Eigen::Vector3d& t) {
  return (F * X).colwise() + t;
}

TEST(FemElement, RestDataReproducesLinearFields) {
  std::mt19937 rng(1);
  const Matrix34d X = test::random_tet(rng, 0.01);
  const TetRestData rest = compute_rest_data(X);
  EXPECT_GT(rest.volume, 0.0);
  EXPECT_NEAR(rest.grad.rowwise().sum().norm(), 0.0, 1e-9 / 0.01);
  Eigen::Matrix3d A;
  A << 1.1, 0.2, -0.3, 0.05, 0.9, 0.4, -0.2, 0.1, 1.3;
  const Eigen::Matrix3d F = deformation_gradient(rest, deform(X, A, Eigen::Vector3d(1, 2, 3)));
  EXPECT_LT((F - A).norm(), 1e-12);
}

TEST(FemElement, PolarRotationIsExactAndProper) {
  std::mt19937 rng(2);
  for (int trial = 0; trial < 200; ++trial) {
    const Eigen::Matrix3d Q = test::random_rotation(rng);
    std::uniform_real_distribution<double> s(0.3, 3.0);
    const Eigen::Matrix3d V = test::random_rotation(rng);
    const Eigen::Matrix3d U = V * Eigen::Vector3d(s(rng), s(rng), s(rng)).asDiagonal() * V.transpose();
    const Eigen::Matrix3d R = polar_rotation(Q * U);
    EXPECT_LT((R - Q).norm(), 1e-12) << trial;
    EXPECT_LT((R.transpose() * R - Eigen::Matrix3d::Identity()).norm(), 1e-13);
  }
  // Inverted F: the closest proper rotation (reflection removed).
  const Eigen::Matrix3d F = Eigen::Vector3d(1.0, 1.0, -0.2).asDiagonal();
  const Eigen::Matrix3d R = polar_rotation(F);
  EXPECT_NEAR(R.determinant(), 1.0, 1e-12);
  EXPECT_LT((R - Eigen::Matrix3d::Identity()).norm(), 1e-12);
}

// Every law.
class FemElementLaw : public ::testing::TestWithParam<MaterialModel> {};
// The large-deformation laws (linear elasticity is not rotation invariant).
class FemNonlinearLaw : public ::testing::TestWithParam<MaterialModel> {};

// Internal forces of one element; for Neo-Hookean also the energy.
Matrix34d element_force(MaterialModel law, const TetRestData& rest, const Matrix34d& x,
                        Matrix12d* K = nullptr, double* energy = nullptr,
                        CorotationalTangent tangent = CorotationalTangent::kSofa) {
  const MaterialParams m = material(law);
  Matrix34d f;
  if (law == MaterialModel::kLinear) {
    linear_element(rest, x, lame_parameters(m), f, K);
  } else if (law == MaterialModel::kCorotational) {
    Eigen::Matrix3d R;
    corotational_element(rest, x, lame_parameters(m), R, f, K, nullptr, tangent);
    if (energy != nullptr) *energy = corotational_energy(rest, x, lame_parameters(m));
  } else {
    EXPECT_TRUE(neo_hookean_element(rest, x, neo_hookean_constants(m), energy, f, K));
  }
  return f;
}

TEST_P(FemNonlinearLaw, ZeroForceUnderLargeRigidMotion) {
  std::mt19937 rng(3);
  for (int trial = 0; trial < 20; ++trial) {
    const Matrix34d X = test::random_tet(rng, 0.01);
    const TetRestData rest = compute_rest_data(X);
    const Eigen::Matrix3d Q = test::random_rotation(rng);
    const Matrix34d x = deform(X, Q, Eigen::Vector3d(0.3, -0.2, 0.1));
    const Matrix34d f = element_force(GetParam(), rest, x);
    // Force scale of a unit strain on this element: E · V / h.
    const double scale = kE * rest.volume / 0.01;
    EXPECT_LT(f.norm(), 1e-10 * scale) << trial;
    // ... and the same stress-free element under stretch is not force-free.
    const Matrix34d stretched =
        deform(X, Q * Eigen::Vector3d(1.01, 1.0, 1.0).asDiagonal(), Eigen::Vector3d::Zero());
    EXPECT_GT(element_force(GetParam(), rest, stretched).norm(), 1e-3 * scale);
  }
}

TEST_P(FemNonlinearLaw, RotatingTheDeformedElementRotatesItsForces) {
  std::mt19937 rng(4);
  const Matrix34d X = test::random_tet(rng, 0.01);
  const TetRestData rest = compute_rest_data(X);
  Eigen::Matrix3d A;
  A << 1.2, 0.1, 0.0, -0.1, 0.85, 0.2, 0.05, 0.0, 1.1;
  const Matrix34d x = deform(X, A, Eigen::Vector3d::Zero());
  const Eigen::Matrix3d Q = test::random_rotation(rng);
  const Matrix34d f = element_force(GetParam(), rest, x);
  const Matrix34d fq = element_force(GetParam(), rest, Q * x);
  EXPECT_LT((fq - Q * f).norm(), 1e-10 * f.norm());
}

TEST_P(FemNonlinearLaw, ForceIsTheEnergyGradient) {
  std::mt19937 rng(5);
  const Matrix34d X = test::random_tet(rng, 0.01);
  const TetRestData rest = compute_rest_data(X);
  Eigen::Matrix3d A;
  A << 1.15, 0.2, -0.1, 0.05, 0.8, 0.3, -0.2, 0.1, 1.25;
  const Matrix34d x = deform(X, test::random_rotation(rng) * A, Eigen::Vector3d::Zero());
  double e0 = 0.0;
  const Matrix34d f = element_force(GetParam(), rest, x, nullptr, &e0);
  const double h = 1e-7 * 0.01;
  Matrix34d fd;
  for (int a = 0; a < 4; ++a) {
    for (int i = 0; i < 3; ++i) {
      Matrix34d xp = x;
      Matrix34d xm = x;
      xp(i, a) += h;
      xm(i, a) -= h;
      double ep = 0.0;
      double em = 0.0;
      element_force(GetParam(), rest, xp, nullptr, &ep);
      element_force(GetParam(), rest, xm, nullptr, &em);
      fd(i, a) = (ep - em) / (2 * h);
    }
  }
  EXPECT_LT((fd - f).norm(), 1e-6 * f.norm()) << "f =\n" << f << "\nfd =\n" << fd;
}

TEST_P(FemElementLaw, TangentIsSymmetricAndMatchesK0AtRest) {
  std::mt19937 rng(6);
  const Matrix34d X = test::random_tet(rng, 0.01);
  const TetRestData rest = compute_rest_data(X);
  Matrix12d K0;
  Matrix34d f;
  linear_element(rest, X, lame_parameters(material(MaterialModel::kLinear)), f, &K0);
  EXPECT_LT(f.norm(), 1e-12);
  Matrix12d K;
  element_force(GetParam(), rest, X, &K);
  EXPECT_LT((K - K.transpose()).norm(), 1e-12 * K.norm());
  EXPECT_LT((K - K0).norm(), 1e-10 * K0.norm());
  // Rigid translations are in the null space.
  Eigen::Matrix<double, 12, 1> t;
  for (int a = 0; a < 4; ++a) t.segment<3>(3 * a) = Eigen::Vector3d(1, -2, 0.5);
  EXPECT_LT((K * t).norm(), 1e-10 * K.norm());
}

TEST_P(FemElementLaw, TangentVersusFiniteDifferences) {
  std::mt19937 rng(7);
  const Matrix34d X = test::random_tet(rng, 0.01);
  const TetRestData rest = compute_rest_data(X);
  Eigen::Matrix3d A;
  A << 1.3, 0.25, -0.1, 0.0, 0.75, 0.3, -0.15, 0.1, 1.2;  // strains of 20–30 %
  const Matrix34d x = deform(X, test::random_rotation(rng) * A, Eigen::Vector3d::Zero());
  Matrix12d K;
  element_force(GetParam(), rest, x, &K);
  const double h = 1e-7 * 0.01;
  Matrix12d fd;
  for (int b = 0; b < 4; ++b) {
    for (int k = 0; k < 3; ++k) {
      Matrix34d xp = x;
      Matrix34d xm = x;
      xp(k, b) += h;
      xm(k, b) -= h;
      const Matrix34d df =
          (element_force(GetParam(), rest, xp) - element_force(GetParam(), rest, xm)) / (2 * h);
      fd.col(3 * b + k) = Eigen::Map<const Eigen::Matrix<double, 12, 1>>(df.data());
    }
  }
  const double rel = (fd - K).norm() / K.norm();
  if (GetParam() == MaterialModel::kCorotational) {
    // SOFA's tangent R K0 Rᵀ omits ∂R/∂x: close to, but not equal to, the
    // exact derivative at finite strain ...
    EXPECT_GT(rel, 1e-3);
    EXPECT_LT(rel, 0.5);
    // ... which the consistent tangent is (and symmetric: f is an energy gradient).
    Matrix12d Kc;
    element_force(GetParam(), rest, x, &Kc, nullptr, CorotationalTangent::kConsistent);
    EXPECT_LT((fd - Kc).norm() / Kc.norm(), 1e-6) << "Kc =\n" << Kc << "\nfd =\n" << fd;
    EXPECT_LT((Kc - Kc.transpose()).norm(), 1e-10 * Kc.norm());
    std::printf("  corotational tangent vs finite differences: SOFA %.3e, consistent %.3e (relative)\n", rel,
                (fd - Kc).norm() / Kc.norm());
  } else {
    EXPECT_LT(rel, 1e-6) << "K =\n" << K << "\nfd =\n" << fd;
  }
}

INSTANTIATE_TEST_SUITE_P(Fem, FemElementLaw,
                         ::testing::Values(MaterialModel::kLinear, MaterialModel::kCorotational,
                                           MaterialModel::kNeoHookean),
                         [](const ::testing::TestParamInfo<MaterialModel>& p) {
                           return std::string(to_string(p.param));
                         });
INSTANTIATE_TEST_SUITE_P(Fem, FemNonlinearLaw,
                         ::testing::Values(MaterialModel::kCorotational, MaterialModel::kNeoHookean),
                         [](const ::testing::TestParamInfo<MaterialModel>& p) {
                           return std::string(to_string(p.param));
                         });

TEST(FemElement, NeoHookeanMatchesTheAbaqusForm) {
  // W = C10 (Ī1 − 3) + (J − 1)² / D1 evaluated by hand for one F.
  const MaterialParams m = material(MaterialModel::kNeoHookean);
  const NeoHookeanConstants c = neo_hookean_constants(m);
  EXPECT_DOUBLE_EQ(c.c10, m.shear_modulus() / 2);
  EXPECT_DOUBLE_EQ(c.d1, 2.0 / m.bulk_modulus());
  Eigen::Matrix3d F;
  F << 1.2, 0.1, 0.0, 0.0, 0.9, 0.05, 0.02, 0.0, 1.05;
  const double J = F.determinant();
  const double i1 = (F.transpose() * F).trace();
  const double expected = c.c10 * (std::pow(J, -2.0 / 3.0) * i1 - 3.0) + (J - 1) * (J - 1) / c.d1;
  EXPECT_NEAR(neo_hookean_energy_density(F, c), expected, 1e-12 * std::abs(expected));
  // Stress-free at rest; inverted elements are rejected.
  EXPECT_LT(neo_hookean_pk1(Eigen::Matrix3d::Identity(), c).norm(), 1e-9);
  std::mt19937 rng(8);
  const Matrix34d X = test::random_tet(rng, 0.01);
  const TetRestData rest = compute_rest_data(X);
  Matrix34d f = Matrix34d::Constant(42.0);
  EXPECT_FALSE(
      neo_hookean_element(rest, deform(X, Eigen::Vector3d(1, 1, -0.5).asDiagonal(), Eigen::Vector3d::Zero()),
                          c, nullptr, f, nullptr));
  EXPECT_EQ(f(0, 0), 42.0);
}

TEST(FemElement, SmallStrainLawsAgree) {
  std::mt19937 rng(9);
  const Matrix34d X = test::random_tet(rng, 0.01);
  const TetRestData rest = compute_rest_data(X);
  Eigen::Matrix3d G;
  G << 0.3, -0.2, 0.5, 0.1, 0.4, -0.3, 0.2, 0.6, -0.1;
  const double eps = 1e-6;
  const Matrix34d x = deform(X, Eigen::Matrix3d::Identity() + eps * G, Eigen::Vector3d::Zero());
  const Matrix34d fl = element_force(MaterialModel::kLinear, rest, x);
  const Matrix34d fc = element_force(MaterialModel::kCorotational, rest, x);
  const Matrix34d fn = element_force(MaterialModel::kNeoHookean, rest, x);
  EXPECT_LT((fc - fl).norm(), 1e-5 * fl.norm());
  EXPECT_LT((fn - fl).norm(), 1e-5 * fl.norm());
}

TEST(FemElement, VonMisesOfUniaxialStress) {
  EXPECT_NEAR(von_mises(Eigen::Vector3d(5e3, 0, 0).asDiagonal()), 5e3, 1e-9);
  EXPECT_NEAR(von_mises(Eigen::Matrix3d::Identity() * 7e3), 0.0, 1e-9);
}

}  // namespace
}  // namespace softgrasp::fem
