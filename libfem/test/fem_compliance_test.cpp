// Constraint-space compliance W, the deformation Jacobian J and the eq. 9
// update, checked against independent linear and nonlinear solves.

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>

#include "fem_test_util.hpp"
#include "softgrasp/core/error.hpp"
#include "softgrasp/fem/compliance.hpp"
#include "softgrasp/fem/fem_step.hpp"
#include "softgrasp/fem/mesh_generators.hpp"
#include "softgrasp/fem/static_solver.hpp"

namespace softgrasp::fem {
namespace {

MaterialParams material(MaterialModel m) {
  MaterialParams p;
  p.model = m;
  p.young_modulus = 100e3;
  p.poisson_ratio = 0.3;
  return p;
}

struct Box {
  TetMesh mesh = make_box_mesh(6, 4, 4, 0.06, 0.04, 0.04);
  std::vector<Index> fixed = mesh.node_groups.at("xmin");
  std::vector<Index> grasp_nodes;
  std::vector<Index> feature_nodes;
  Box() {
    const auto& xmax = mesh.node_groups.at("xmax");
    const auto& top = mesh.node_groups.at("zmax");
    grasp_nodes = {xmax[7], top[20]};
    for (std::size_t k = 0; k < top.size(); k += 3) {
      if (std::find(grasp_nodes.begin(), grasp_nodes.end(), top[k]) == grasp_nodes.end() &&
          std::find(fixed.begin(), fixed.end(), top[k]) == fixed.end()) {
        feature_nodes.push_back(top[k]);
      }
    }
  }
  [[nodiscard]] std::vector<ConstraintPoint> points(const std::vector<Index>& nodes) const {
    std::vector<ConstraintPoint> out;
    for (Index n : nodes) out.push_back(ConstraintPoint::at_node(n));
    return out;
  }
};

TEST(FemCompliance, WIsSymmetricAndWggPositiveDefinite) {
  const Box box;
  const Model model(box.mesh, material(MaterialModel::kCorotational), box.fixed);
  Workspace ws(model);
  Compliance c(model, ws, box.points(box.feature_nodes), box.points(box.grasp_nodes));
  ASSERT_EQ(control_step(model, ws, c), StepStatus::kOk);
  const Eigen::MatrixXd& Wgg = c.w_gg();
  EXPECT_LT((Wgg - Wgg.transpose()).norm(), 1e-12 * Wgg.norm());
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(Wgg);
  EXPECT_GT(eig.eigenvalues().minCoeff(), 0.0);
  const Eigen::MatrixXd C = c.w_gg_cholesky().triangularView<Eigen::Lower>();
  EXPECT_LT((C * C.transpose() - Wgg).norm(), 1e-12 * Wgg.norm());
  Eigen::VectorXd b = Eigen::VectorXd::LinSpaced(Wgg.rows(), -1.0, 2.0);
  Eigen::VectorXd x(Wgg.rows());
  ASSERT_EQ(c.solve_grasp_compliance(b, x), StepStatus::kOk);
  EXPECT_LT((Wgg * x - b).norm(), 1e-10 * b.norm());
  // Swapping the roles of the sets gives W_gf = W_fgᵀ.
  Compliance swapped(model, ws, box.points(box.grasp_nodes), box.points(box.feature_nodes));
  ASSERT_EQ(swapped.compute(model, ws), StepStatus::kOk);
  EXPECT_LT((swapped.w_fg() - c.w_fg().transpose()).norm(), 1e-12 * c.w_fg().norm());
  EXPECT_EQ(c.jacobian().rows(), 3 * c.num_features());
  EXPECT_EQ(c.jacobian().cols(), 3 * c.num_grasps());
  EXPECT_LT((c.jacobian() * Wgg - c.w_fg()).norm(), 1e-9 * c.w_fg().norm());
}

// J against an independent solve: prescribe the grasp displacement as a
// Dirichlet condition on a second model and solve the linear problem.
TEST(FemCompliance, JacobianEqualsAPrescribedGraspSolve) {
  const Box box;
  const Model model(box.mesh, material(MaterialModel::kLinear), box.fixed);
  Workspace ws(model);
  Compliance c(model, ws, box.points(box.feature_nodes), box.points(box.grasp_nodes));
  ASSERT_EQ(control_step(model, ws, c), StepStatus::kOk);

  Loads loads;
  Eigen::VectorXd dg(3 * c.num_grasps());
  dg << 1e-4, -2e-4, 3e-4, -1e-4, 0.5e-4, 2e-4;
  for (int g = 0; g < c.num_grasps(); ++g) {
    loads.displacements.push_back({box.grasp_nodes[static_cast<std::size_t>(g)], dg.segment<3>(3 * g)});
  }
  const StaticResult r = solve_static(box.mesh, material(MaterialModel::kLinear), box.fixed, loads);
  ASSERT_TRUE(r.converged()) << r.message;
  Eigen::VectorXd df(3 * c.num_features());
  for (int f = 0; f < c.num_features(); ++f) {
    df.segment<3>(3 * f) = r.displacement.col(box.feature_nodes[static_cast<std::size_t>(f)]);
  }
  const Eigen::VectorXd predicted = c.jacobian() * dg;
  EXPECT_LT((predicted - df).norm(), 1e-9 * df.norm())
      << "J dg = " << predicted.head(6).transpose() << "\nsolve = " << df.head(6).transpose();
}

// With the consistent Neo-Hookean tangent at a deformed state, J is the
// derivative of the nonlinear feature response: compare with central
// differences of two nonlinear solves.
TEST(FemCompliance, NeoHookeanJacobianMatchesNonlinearFiniteDifferences) {
  const Box box;
  const MaterialParams m = material(MaterialModel::kNeoHookean);
  std::vector<Index> constrained = box.fixed;
  constrained.insert(constrained.end(), box.grasp_nodes.begin(), box.grasp_nodes.end());
  // Pre-deform: lift the first grasp point by 8 mm, pull the second 4 mm.
  Eigen::Matrix3Xd u0 = Eigen::Matrix3Xd::Zero(3, box.mesh.num_nodes());
  u0.col(box.grasp_nodes[0]) = Eigen::Vector3d(0.002, 0.0, 0.008);
  u0.col(box.grasp_nodes[1]) = Eigen::Vector3d(0.0, -0.004, 0.0);
  const Eigen::Matrix3Xd no_force = Eigen::Matrix3Xd::Zero(3, box.mesh.num_nodes());
  StaticSettings settings;
  settings.load_steps = 2;
  settings.residual_tolerance = 1e-11;

  auto feature_response = [&](const Eigen::Matrix3Xd& u) {
    const Model mg(box.mesh, m, constrained);
    Workspace wg(mg);
    StaticSolver solver(mg);
    const StaticReport rep = solver.solve(mg, wg, no_force, u, settings);
    EXPECT_TRUE(rep.converged()) << rep.message;
    Eigen::VectorXd out(3 * static_cast<Eigen::Index>(box.feature_nodes.size()));
    for (std::size_t f = 0; f < box.feature_nodes.size(); ++f) {
      out.segment<3>(static_cast<Eigen::Index>(3 * f)) = wg.positions().col(box.feature_nodes[f]);
    }
    return std::make_pair(out, Eigen::Matrix3Xd(wg.positions()));
  };
  const auto [f0, x0] = feature_response(u0);

  // J at the deformed equilibrium from the model with grasp points free.
  const Model model(box.mesh, m, box.fixed);
  Workspace ws(model);
  ws.positions() = x0;
  Compliance c(model, ws, box.points(box.feature_nodes), box.points(box.grasp_nodes));
  ASSERT_EQ(control_step(model, ws, c), StepStatus::kOk);

  const double h = 1e-5;
  for (int col = 0; col < 3 * c.num_grasps(); ++col) {
    Eigen::Matrix3Xd up = u0;
    Eigen::Matrix3Xd um = u0;
    up(col % 3, box.grasp_nodes[static_cast<std::size_t>(col / 3)]) += h;
    um(col % 3, box.grasp_nodes[static_cast<std::size_t>(col / 3)]) -= h;
    const Eigen::VectorXd fd = (feature_response(up).first - feature_response(um).first) / (2 * h);
    EXPECT_LT((c.jacobian().col(col) - fd).norm(), 1e-5 * fd.norm() + 1e-9) << "column " << col;
  }
}

TEST(FemCompliance, Eq9UpdateEqualsALinearSolveWithGraspForces) {
  const Box box;
  const Model model(box.mesh, material(MaterialModel::kCorotational), box.fixed);
  Workspace ws(model);
  // Barycentric grasp points on surface triangles of the top face.
  const auto& top = box.mesh.node_groups.at("zmax");
  std::vector<ConstraintPoint> grasps(2);
  grasps[0].nodes = {top[8], top[9], top[15]};
  grasps[0].weights = {0.2, 0.5, 0.3};
  grasps[1] = ConstraintPoint::at_node(box.grasp_nodes[0]);
  Compliance c(model, ws, box.points(box.feature_nodes), grasps);
  ASSERT_EQ(control_step(model, ws, c), StepStatus::kOk);

  Eigen::VectorXd dl(6);
  dl << 0.1, -0.2, 0.3, 0.05, 0.0, -0.1;  // N
  // Reference: K dx = H_gᵀ Δλ by a single-column solve.
  Eigen::VectorXd rhs = Eigen::VectorXd::Zero(model.num_dofs());
  for (int g = 0; g < 2; ++g) {
    for (std::size_t k = 0; k < 3; ++k) {
      const Index n = grasps[static_cast<std::size_t>(g)].nodes[k];
      if (n < 0) continue;
      rhs.segment<3>(model.dof(n)) += grasps[static_cast<std::size_t>(g)].weights[k] * dl.segment<3>(3 * g);
    }
  }
  Eigen::VectorXd dx(model.num_dofs());
  ASSERT_TRUE(ws.solver().solve(rhs.data(), dx.data(), 1));
  Eigen::Matrix3Xd expected = ws.positions();
  scatter_add_free(model, dx, 1.0, expected);

  Eigen::VectorXd g_before(6);
  c.grasp_positions(ws, g_before);
  ASSERT_EQ(c.apply_force_increment(model, ws, dl), StepStatus::kOk);
  EXPECT_LT((ws.positions() - expected).norm(), 1e-12 * (expected - box.mesh.nodes).norm() + 1e-15);
  // The grasp points moved by W_gg Δλ (eq. 7).
  Eigen::VectorXd g_after(6);
  c.grasp_positions(ws, g_after);
  EXPECT_LT(((g_after - g_before) - c.w_gg() * dl).norm(), 1e-10 * (c.w_gg() * dl).norm());
  // Position control: Δλ = W_gg⁻¹ Δδ_g moves them by exactly Δδ_g.
  Eigen::VectorXd dd(6);
  dd << 1e-4, 0.0, -2e-4, 0.0, 3e-4, 0.0;
  c.grasp_positions(ws, g_before);
  ASSERT_EQ(c.apply_grasp_displacement(model, ws, dd), StepStatus::kOk);
  c.grasp_positions(ws, g_after);
  EXPECT_LT(((g_after - g_before) - dd).norm(), 1e-10 * dd.norm());
  EXPECT_EQ(c.apply_force_increment(model, ws, Eigen::VectorXd::Zero(3)), StepStatus::kInvalidArgument);
}

// Restricting the backward solve to what W needs changes nothing in W, J or
// the eq. 9 update (which then solves on its own).
TEST(FemCompliance, PartialResponseGivesTheSameResults) {
  const Box box;
  const Model model(box.mesh, material(MaterialModel::kCorotational), box.fixed);
  Workspace ws(model);
  const auto features = box.points(box.feature_nodes);
  const auto grasps = box.points(box.grasp_nodes);
  Compliance full(model, ws, features, grasps);
  Compliance partial(model, ws, features, grasps, {false});
  ASSERT_EQ(control_step(model, ws, full), StepStatus::kOk);
  ASSERT_EQ(partial.compute(model, ws), StepStatus::kOk);
  EXPECT_LT((full.w_gg() - partial.w_gg()).norm(), 1e-13 * full.w_gg().norm());
  EXPECT_LT((full.w_fg() - partial.w_fg()).norm(), 1e-13 * full.w_fg().norm());
  EXPECT_LT((full.jacobian() - partial.jacobian()).norm(), 1e-12 * full.jacobian().norm());
  Eigen::VectorXd dd(6);
  dd << 1e-3, -2e-3, 3e-3, 0.0, 1e-3, -1e-3;
  const Eigen::Matrix3Xd x0 = ws.positions();
  ASSERT_EQ(full.apply_grasp_displacement(model, ws, dd), StepStatus::kOk);
  const Eigen::Matrix3Xd x_full = ws.positions();
  ws.positions() = x0;
  ASSERT_EQ(partial.apply_grasp_displacement(model, ws, dd), StepStatus::kOk);
  EXPECT_LT((ws.positions() - x_full).norm(), 1e-12 * (x_full - x0).norm());
  EXPECT_GT((x_full - x0).norm(), 0.0);
}

TEST(FemCompliance, SetupRejectsGraspsOnFixedNodesAndBadPoints) {
  const Box box;
  const Model model(box.mesh, material(MaterialModel::kCorotational), box.fixed);
  Workspace ws(model);
  const auto features = box.points(box.feature_nodes);
  EXPECT_THROW(Compliance(model, ws, features, {ConstraintPoint::at_node(box.fixed[3])}), core::InputError);
  ConstraintPoint touching;
  touching.nodes = {box.fixed[0], box.grasp_nodes[0], -1};
  touching.weights = {0.5, 0.5, 0.0};
  EXPECT_THROW(Compliance(model, ws, features, {touching}), core::InputError);
  EXPECT_THROW(Compliance(model, ws, features, {}), core::InputError);
  EXPECT_THROW(Compliance(model, ws, features, {ConstraintPoint::at_node(box.mesh.num_nodes())}),
               core::InputError);
  ConstraintPoint zero;
  zero.nodes = {box.grasp_nodes[0], -1, -1};
  EXPECT_THROW(Compliance(model, ws, features, {zero}), core::InputError);
  try {
    Compliance bad(model, ws, features, {ConstraintPoint::at_node(box.fixed[3])});
  } catch (const core::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("fixed"), std::string::npos) << e.what();
  }
  // Features may touch fixed nodes: those rows of W are zero.
  Compliance ok(model, ws, {ConstraintPoint::at_node(box.fixed[0])}, box.points(box.grasp_nodes));
  ASSERT_EQ(ok.compute(model, ws), StepStatus::kOk);
  EXPECT_EQ(ok.w_fg().norm(), 0.0);
}

TEST(FemCompliance, DependentGraspPointsAreReported) {
  const Box box;
  const Model model(box.mesh, material(MaterialModel::kLinear), box.fixed);
  Workspace ws(model);
  const auto grasps = box.points({box.grasp_nodes[0], box.grasp_nodes[0]});  // the same point twice
  Compliance c(model, ws, box.points(box.feature_nodes), grasps);
  EXPECT_EQ(control_step(model, ws, c), StepStatus::kComplianceNotPositiveDefinite);
}

}  // namespace
}  // namespace softgrasp::fem
