// Static nonlinear solve: patch tests, the laws' agreement at small strain,
// a cantilever against beam theory under refinement, large deformation with
// load stepping, continuation, failure statuses and input errors.

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <numeric>
#include <random>

#include "fem_test_util.hpp"
#include "softgrasp/core/error.hpp"
#include "softgrasp/fem/fem_step.hpp"
#include "softgrasp/fem/mesh_generators.hpp"
#include "softgrasp/fem/static_solver.hpp"
#include "softgrasp/fem/von_mises.hpp"

namespace softgrasp::fem {
namespace {

MaterialParams material(MaterialModel m, double E = 100e3, double nu = 0.3) {
  MaterialParams p;
  p.model = m;
  p.young_modulus = E;
  p.poisson_ratio = nu;
  return p;
}

// ---------------------------------------------------------------------------
// Patch test: prescribe x = F X + c on the boundary of a box with perturbed
// interior nodes; the interior must follow the same homogeneous field.

struct PatchCase {
  MaterialModel law;
  bool large;  // large rotation + finite stretch (nonlinear laws only)
};

class FemPatch : public ::testing::TestWithParam<PatchCase> {};

TEST_P(FemPatch, HomogeneousDeformationIsReproducedExactly) {
  const double L = 0.04;
  TetMesh mesh = make_box_mesh(4, 4, 4, L, L, L);
  const Eigen::Vector3d lo = Eigen::Vector3d::Zero();
  const Eigen::Vector3d hi = Eigen::Vector3d::Constant(L);
  const std::vector<Index> boundary = test::nodes_on_box_boundary(mesh, lo, hi);
  std::vector<char> on_boundary(static_cast<std::size_t>(mesh.num_nodes()), 0);
  for (Index b : boundary) on_boundary[static_cast<std::size_t>(b)] = 1;
  std::mt19937 rng(21);
  std::uniform_real_distribution<double> u(-0.12, 0.12);
  for (Index i = 0; i < mesh.num_nodes(); ++i) {
    if (on_boundary[static_cast<std::size_t>(i)] == 0) {
      mesh.nodes.col(i) += (L / 4) * Eigen::Vector3d(u(rng), u(rng), u(rng));
    }
  }
  Eigen::Matrix3d F;
  if (GetParam().large) {
    const Eigen::Matrix3d R =
        Eigen::AngleAxisd(0.6, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
    Eigen::Matrix3d S;
    S << 1.06, 0.02, -0.01, 0.02, 0.96, 0.03, -0.01, 0.03, 1.03;
    F = R * S;
  } else {
    F << 1e-3, 2e-4, -3e-4, -1e-4, -5e-4, 4e-4, 2e-4, 1e-4, 7e-4;
    F += Eigen::Matrix3d::Identity();
  }
  const Eigen::Vector3d c(1e-3, -2e-3, 5e-4);
  Loads loads;
  for (Index b : boundary) {
    const Eigen::Vector3d X = mesh.nodes.col(b);
    loads.displacements.push_back({b, F * X + c - X});
  }
  StaticSettings settings;
  settings.residual_tolerance = 1e-13;
  settings.displacement_tolerance = 1e-13;
  settings.load_steps = GetParam().large ? 4 : 1;
  settings.max_iterations = 60;
  const StaticResult r = solve_static(mesh, material(GetParam().law), {}, loads, settings);
  ASSERT_TRUE(r.converged()) << r.message;
  double max_u = 0.0;
  double max_err = 0.0;
  for (Index i = 0; i < mesh.num_nodes(); ++i) {
    const Eigen::Vector3d X = mesh.nodes.col(i);
    const Eigen::Vector3d expected = F * X + c - X;
    max_u = std::max(max_u, expected.norm());
    max_err = std::max(max_err, (r.displacement.col(i) - expected).norm());
  }
  EXPECT_LT(max_err, 1e-10 * max_u) << "max error " << max_err << " m of max displacement " << max_u << " m";
  // Uniform strain: the same stress everywhere.
  const std::vector<double> vm = von_mises_stress(mesh, material(GetParam().law), r.displacement);
  const auto [mn, mx] = std::minmax_element(vm.begin(), vm.end());
  EXPECT_LT(*mx - *mn, 1e-7 * *mx);
  EXPECT_GT(*mn, 0.0);
}

INSTANTIATE_TEST_SUITE_P(Fem, FemPatch,
                         ::testing::Values(PatchCase{MaterialModel::kLinear, false},
                                           PatchCase{MaterialModel::kCorotational, false},
                                           PatchCase{MaterialModel::kCorotational, true},
                                           PatchCase{MaterialModel::kNeoHookean, false},
                                           PatchCase{MaterialModel::kNeoHookean, true}),
                         [](const ::testing::TestParamInfo<PatchCase>& p) {
                           return std::string(to_string(p.param.law)) + (p.param.large ? "_large" : "_small");
                         });

// ---------------------------------------------------------------------------
// Cantilever: length L along x, square section a × a, clamped at x = 0,
// transverse tip load P (−z) spread over the tip face as a uniform traction.

struct Cantilever {
  TetMesh mesh;
  std::vector<Index> clamped;
  std::vector<Index> tip;
  Loads loads;
};

Cantilever make_cantilever(int m, double L, double a, double P) {
  Cantilever c;
  c.mesh = make_box_mesh(10 * m, m, m, L, a, a);
  c.clamped = c.mesh.node_groups.at("xmin");
  c.tip = c.mesh.node_groups.at("xmax");
  // Consistent nodal forces of a uniform traction on a structured face.
  double total = 0.0;
  std::vector<double> w(c.tip.size());
  for (std::size_t k = 0; k < c.tip.size(); ++k) {
    const Eigen::Vector3d X = c.mesh.nodes.col(c.tip[k]);
    auto edge = [&](double v) { return (std::abs(v) < 1e-12 || std::abs(v - a) < 1e-12) ? 0.5 : 1.0; };
    w[k] = edge(X.y()) * edge(X.z());
    total += w[k];
  }
  for (std::size_t k = 0; k < c.tip.size(); ++k) {
    c.loads.forces.push_back({c.tip[k], Eigen::Vector3d(0, 0, -P * w[k] / total)});
  }
  return c;
}

double tip_deflection(const Cantilever& c, const Eigen::Matrix3Xd& u) {
  double sum = 0.0;
  for (Index t : c.tip) sum += u(2, t);
  return -sum / static_cast<double>(c.tip.size());
}

TEST(FemCantilever, ConvergesToTimoshenkoUnderRefinement) {
  const double L = 0.1;
  const double a = 0.01;
  const double E = 1e6;
  const double nu = 0.3;
  const double P = 0.01;  // N: linear regime
  const double I = a * a * a * a / 12.0;
  const double G = E / (2 * (1 + nu));
  const double kappa = 10 * (1 + nu) / (12 + 11 * nu);  // Cowper, rectangle
  const double reference = P * L * L * L / (3 * E * I) + P * L / (kappa * G * a * a);
  std::vector<double> errors;
  for (int m : {1, 2, 4, 8}) {
    const Cantilever c = make_cantilever(m, L, a, P);
    const StaticResult r = solve_static(c.mesh, material(MaterialModel::kLinear, E, nu), c.clamped, c.loads);
    ASSERT_TRUE(r.converged()) << r.message;
    const double d = tip_deflection(c, r.displacement);
    errors.push_back((reference - d) / reference);
    std::printf(
        "  cantilever %2d x %d x %d cells (%6d tets): tip %.6e m, Timoshenko %.6e m, error %+.2f %%\n",
        10 * m, m, m, c.mesh.num_tets(), d, reference, 100 * errors.back());
  }
  // Linear tets are too stiff: deflection short of the reference, the error
  // falling monotonically with refinement, below 10 % on the finest mesh.
  for (std::size_t k = 0; k < errors.size(); ++k) {
    EXPECT_GT(errors[k], 0.0) << k;
    if (k > 0) {
      EXPECT_LT(errors[k], errors[k - 1]) << k;
    }
  }
  EXPECT_LT(errors.back(), 0.10);
}

TEST(FemStatic, LinearProblemTakesOneNewtonIteration) {
  const Cantilever c = make_cantilever(2, 0.1, 0.01, 0.01);
  const StaticResult r = solve_static(c.mesh, material(MaterialModel::kLinear, 1e6), c.clamped, c.loads);
  ASSERT_TRUE(r.converged()) << r.message;
  EXPECT_EQ(r.total_iterations, 1);
  ASSERT_EQ(r.steps.size(), 1u);
  EXPECT_LT(r.relative_residual, 1e-10);
  EXPECT_EQ(r.displacement.col(c.clamped[0]).norm(), 0.0);
}

TEST(FemStatic, TheThreeLawsAgreeAtSmallStrain) {
  const Cantilever c = make_cantilever(2, 0.1, 0.01, 1e-5);  // tip ~1e-5 of the length
  std::vector<Eigen::Matrix3Xd> u;
  for (MaterialModel law :
       {MaterialModel::kLinear, MaterialModel::kCorotational, MaterialModel::kNeoHookean}) {
    StaticSettings s;
    s.residual_tolerance = 1e-12;
    const StaticResult r = solve_static(c.mesh, material(law, 1e6), c.clamped, c.loads, s);
    ASSERT_TRUE(r.converged()) << to_string(law) << ": " << r.message;
    u.push_back(r.displacement);
  }
  const double scale = u[0].cwiseAbs().maxCoeff();
  EXPECT_GT(scale, 0.0);
  EXPECT_LT((u[1] - u[0]).cwiseAbs().maxCoeff(), 1e-4 * scale);
  EXPECT_LT((u[2] - u[0]).cwiseAbs().maxCoeff(), 1e-4 * scale);
  // ... and differ at large deflection (geometric nonlinearity matters).
  const Cantilever big = make_cantilever(2, 0.1, 0.01, 2.0);
  StaticSettings s;
  s.load_steps = 4;
  const StaticResult lin =
      solve_static(big.mesh, material(MaterialModel::kLinear, 1e6), big.clamped, big.loads, s);
  const StaticResult cor =
      solve_static(big.mesh, material(MaterialModel::kCorotational, 1e6), big.clamped, big.loads, s);
  ASSERT_TRUE(lin.converged() && cor.converged()) << lin.message << " / " << cor.message;
  EXPECT_GT(std::abs(tip_deflection(big, lin.displacement) - tip_deflection(big, cor.displacement)),
            0.05 * tip_deflection(big, lin.displacement));
}

class FemLargeDeformation : public ::testing::TestWithParam<MaterialModel> {};

TEST_P(FemLargeDeformation, LoadSteppingConvergesAndReports) {
  // Tip load P L² / EI ≈ 1.5 for this mesh's bending stiffness: a deflection
  // of ~40 % of the length (elastica).
  const Cantilever c = make_cantilever(2, 0.1, 0.01, 0.25);
  StaticSettings s;
  s.load_steps = 5;
  const StaticResult r = solve_static(c.mesh, material(GetParam(), 1e6), c.clamped, c.loads, s);
  ASSERT_TRUE(r.converged()) << r.message;
  EXPECT_GE(r.steps.size(), 5u);
  EXPECT_DOUBLE_EQ(r.steps.back().load_factor, 1.0);
  EXPECT_DOUBLE_EQ(r.load_factor, 1.0);
  for (std::size_t k = 1; k < r.steps.size(); ++k)
    EXPECT_GT(r.steps[k].load_factor, r.steps[k - 1].load_factor);
  EXPECT_LE(r.relative_residual, s.residual_tolerance);
  EXPECT_EQ(r.total_iterations,
            std::accumulate(r.steps.begin(), r.steps.end(), 0,
                            [](int n, const LoadStepReport& st) { return n + st.iterations; }));
  const double d = tip_deflection(c, r.displacement);
  EXPECT_GT(d, 0.2 * 0.1);
  EXPECT_LT(d, 0.6 * 0.1);
  std::printf("  %s: tip deflection %.4f m, %zu steps, %d iterations, %d cuts, |r|/ref %.2e\n",
              std::string(to_string(GetParam())).c_str(), d, r.steps.size(), r.total_iterations, r.step_cuts,
              r.relative_residual);
  // Consistent tangents (Neo-Hookean; corotational in the static solver):
  // quadratic convergence, few iterations per step.
  for (const LoadStepReport& st : r.steps) EXPECT_LE(st.iterations, 8);
  if (GetParam() == MaterialModel::kCorotational) {
    // With SOFA's tangent Newton converges only linearly: many more iterations.
    StaticSettings sofa = s;
    sofa.corotational_tangent = CorotationalTangent::kSofa;
    sofa.max_iterations = 200;
    const StaticResult rs = solve_static(c.mesh, material(GetParam(), 1e6), c.clamped, c.loads, sofa);
    ASSERT_TRUE(rs.converged()) << rs.message;
    EXPECT_GT(rs.total_iterations, 2 * r.total_iterations);
    EXPECT_LT((rs.displacement - r.displacement).cwiseAbs().maxCoeff(), 1e-6 * d);
    std::printf("  corotational with SOFA's tangent: %d iterations (consistent: %d)\n", rs.total_iterations,
                r.total_iterations);
  }
}

INSTANTIATE_TEST_SUITE_P(Fem, FemLargeDeformation,
                         ::testing::Values(MaterialModel::kCorotational, MaterialModel::kNeoHookean),
                         [](const ::testing::TestParamInfo<MaterialModel>& p) {
                           return std::string(to_string(p.param));
                         });

TEST(FemStatic, ContinuationFromAPreviousEquilibrium) {
  const Cantilever c = make_cantilever(2, 0.1, 0.01, 1.5);
  const MaterialParams m = material(MaterialModel::kNeoHookean, 1e6);
  const Model model(c.mesh, m, c.clamped);
  Eigen::Matrix3Xd f = Eigen::Matrix3Xd::Zero(3, c.mesh.num_nodes());
  for (const NodalForce& nf : c.loads.forces) f.col(nf.node) += nf.force;
  const Eigen::Matrix3Xd u0 = Eigen::Matrix3Xd::Zero(3, c.mesh.num_nodes());
  StaticSettings s;
  s.residual_tolerance = 1e-11;
  s.load_steps = 3;
  Workspace one(model);
  StaticSolver direct(model);
  ASSERT_TRUE(direct.solve(model, one, f, u0, s).converged());
  Workspace two(model);
  StaticSolver stepwise(model);
  const Eigen::Matrix3Xd half = 0.5 * f;
  ASSERT_TRUE(stepwise.solve(model, two, half, u0, s).converged());
  EXPECT_LT((stepwise.applied_forces() - half).norm(), 1e-15);
  ASSERT_TRUE(stepwise.solve(model, two, f, u0, s).converged());
  EXPECT_LT((one.positions() - two.positions()).norm(), 1e-8 * (one.positions() - c.mesh.nodes).norm());
  // Solving again with nothing changed takes no iteration.
  const StaticReport again = stepwise.solve(model, two, f, u0, s);
  EXPECT_TRUE(again.converged());
  EXPECT_EQ(again.total_iterations, 0);
}

TEST(FemStatic, NonConvergenceIsAStatusNotAnException) {
  const Cantilever c = make_cantilever(2, 0.1, 0.01, 2.5);
  StaticSettings s;
  s.max_iterations = 1;  // a nonlinear problem cannot converge in one iteration
  s.max_step_cuts = 3;
  s.residual_tolerance = 1e-12;
  const StaticResult r =
      solve_static(c.mesh, material(MaterialModel::kNeoHookean, 1e6), c.clamped, c.loads, s);
  EXPECT_FALSE(r.converged());
  EXPECT_EQ(r.status, StaticStatus::kNotConverged);
  EXPECT_EQ(r.step_cuts, 4);
  EXPECT_LT(r.load_factor, 1.0);
  EXPECT_NE(r.message.find("not converged"), std::string::npos) << r.message;
  EXPECT_EQ(r.displacement.cols(), c.mesh.num_nodes());
}

TEST(FemStatic, UnavoidableInversionIsDetectedAndReported) {
  // One cube: node 7 = (h, h, h) is driven through the opposite corner while
  // the nodes of the bottom face and of y = 0 stay fixed; the tet (0, 1, 3, 7)
  // has only fixed nodes besides 7 and must invert once 7 crosses z = 0.
  const double h = 0.01;
  const TetMesh mesh = make_box_mesh(1, 1, 1, h, h, h);
  const std::vector<Index> fixed = {0, 1, 2, 3, 4, 5};
  Loads loads;
  loads.displacements.push_back({7, Eigen::Vector3d(-2 * h, -2 * h, -2 * h)});
  for (MaterialModel law : {MaterialModel::kCorotational, MaterialModel::kNeoHookean}) {
    StaticSettings s;
    s.load_steps = 4;
    s.max_step_cuts = 6;
    const StaticResult r = solve_static(mesh, material(law), fixed, loads, s);
    EXPECT_FALSE(r.converged()) << to_string(law);
    EXPECT_EQ(r.status, StaticStatus::kInvertedElement) << to_string(law) << ": " << r.message;
    EXPECT_GT(r.load_factor, 0.2);
    EXPECT_LT(r.load_factor, 0.5);
    // The returned state is the last accepted equilibrium: node 7 on its path.
    EXPECT_NEAR(r.displacement(2, 7), -2 * h * r.load_factor, 1e-12);
  }
}

TEST(FemStatic, InputErrorsThrowWithAClearMessage) {
  const Cantilever c = make_cantilever(1, 0.1, 0.01, 1.0);
  const MaterialParams m = material(MaterialModel::kLinear);
  auto message = [&](const Loads& loads, std::span<const Index> fixed) {
    try {
      (void)solve_static(c.mesh, m, fixed, loads);
    } catch (const core::InputError& e) {
      return std::string(e.what());
    }
    return std::string("no exception");
  };
  Loads on_fixed;
  on_fixed.forces.push_back({c.clamped[0], Eigen::Vector3d(1, 0, 0)});
  EXPECT_NE(message(on_fixed, c.clamped).find("fixed"), std::string::npos);
  Loads both;
  both.displacements.push_back({c.clamped[0], Eigen::Vector3d(1e-3, 0, 0)});
  EXPECT_NE(message(both, c.clamped).find("both fixed and"), std::string::npos);
  Loads twice;
  twice.displacements.push_back({c.tip[0], Eigen::Vector3d(1e-3, 0, 0)});
  twice.displacements.push_back({c.tip[0], Eigen::Vector3d(2e-3, 0, 0)});
  EXPECT_NE(message(twice, c.clamped).find("two prescribed"), std::string::npos);
  Loads range;
  range.forces.push_back({c.mesh.num_nodes() + 5, Eigen::Vector3d(1, 0, 0)});
  EXPECT_NE(message(range, c.clamped).find("out of range"), std::string::npos);
  Loads nan;
  nan.forces.push_back({c.tip[0], Eigen::Vector3d(std::nan(""), 0, 0)});
  EXPECT_NE(message(nan, c.clamped).find("not finite"), std::string::npos);
  EXPECT_NE(message(c.loads, {}).find("rigid-body"), std::string::npos);
}

}  // namespace
}  // namespace softgrasp::fem
