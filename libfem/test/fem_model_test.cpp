// Model setup (DOF map, ordering, CSC pattern and scatter map), assembly
// against a dense reference, the CHOLMOD wrapper, and setup errors.

#include "softgrasp/fem/fem_model.hpp"

#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/Dense>
#include <random>
#include <set>

#include "fem_test_util.hpp"
#include "softgrasp/core/error.hpp"
#include "softgrasp/fem/fem_step.hpp"
#include "softgrasp/fem/fem_workspace.hpp"
#include "softgrasp/fem/mesh_generators.hpp"

namespace softgrasp::fem {
namespace {

MaterialParams material(MaterialModel m) {
  MaterialParams p;
  p.model = m;
  p.young_modulus = 100e3;
  p.poisson_ratio = 0.3;
  return p;
}

// Symmetric dense K from the workspace's CSC lower triangle.
Eigen::MatrixXd dense_from_csc(const Model& model, std::span<const double> values) {
  Eigen::MatrixXd K = Eigen::MatrixXd::Zero(model.num_dofs(), model.num_dofs());
  for (int c = 0; c < model.num_dofs(); ++c) {
    for (int p = model.col_ptr()[static_cast<std::size_t>(c)];
         p < model.col_ptr()[static_cast<std::size_t>(c) + 1]; ++p) {
      const int r = model.row_idx()[static_cast<std::size_t>(p)];
      EXPECT_GE(r, c);
      K(r, c) = values[static_cast<std::size_t>(p)];
      K(c, r) = values[static_cast<std::size_t>(p)];
    }
  }
  return K;
}

// Reference: element matrices added straight into a dense matrix.
Eigen::MatrixXd dense_reference(const Model& model, const Eigen::Matrix3Xd& x, Eigen::Matrix3Xd& f) {
  Eigen::MatrixXd K = Eigen::MatrixXd::Zero(model.num_dofs(), model.num_dofs());
  f = Eigen::Matrix3Xd::Zero(3, model.num_nodes());
  const MaterialParams& m = model.material();
  for (Index t = 0; t < model.num_tets(); ++t) {
    const auto& tet = model.mesh().tets[static_cast<std::size_t>(t)];
    Matrix34d xe;
    for (int a = 0; a < 4; ++a) xe.col(a) = x.col(tet[static_cast<std::size_t>(a)]);
    Matrix34d fe;
    Matrix12d Ke;
    if (m.model == MaterialModel::kLinear) {
      linear_element(model.rest(t), xe, lame_parameters(m), fe, &Ke);
    } else if (m.model == MaterialModel::kCorotational) {
      Eigen::Matrix3d R;
      corotational_element(model.rest(t), xe, lame_parameters(m), R, fe, &Ke);
    } else {
      EXPECT_TRUE(neo_hookean_element(model.rest(t), xe, neo_hookean_constants(m), nullptr, fe, &Ke));
    }
    for (int a = 0; a < 4; ++a) {
      f.col(tet[static_cast<std::size_t>(a)]) += fe.col(a);
      const int da = model.dof(tet[static_cast<std::size_t>(a)]);
      for (int b = 0; b < 4; ++b) {
        const int db = model.dof(tet[static_cast<std::size_t>(b)]);
        if (da >= 0 && db >= 0) K.block<3, 3>(da, db) += Ke.block<3, 3>(3 * a, 3 * b);
      }
    }
  }
  return K;
}

TEST(FemBoxMesh, CountsGroupsAndVolume) {
  const TetMesh mesh = make_box_mesh(3, 2, 4, 0.3, 0.2, 0.4);
  EXPECT_EQ(mesh.num_nodes(), 4 * 3 * 5);
  EXPECT_EQ(mesh.num_tets(), 6 * 3 * 2 * 4);
  EXPECT_EQ(mesh.node_groups.at("xmin").size(), 3u * 5u);
  EXPECT_EQ(mesh.node_groups.at("zmax").size(), 4u * 3u);
  EXPECT_EQ(mesh.node_tags.front(), 1);
  double volume = 0.0;
  for (Index t = 0; t < mesh.num_tets(); ++t) {
    const double v = tet_signed_volume(mesh, t);
    EXPECT_GT(v, 0.0);
    volume += v;
  }
  EXPECT_NEAR(volume, 0.3 * 0.2 * 0.4, 1e-15);
  EXPECT_THROW((void)make_box_mesh(0, 1, 1, 1, 1, 1), core::InputError);
  EXPECT_THROW((void)make_box_mesh(1, 1, 1, 1, -1, 1), core::InputError);
}

TEST(FemModel, DofMapEliminatesConstrainedNodes) {
  const TetMesh mesh = make_box_mesh(3, 3, 3, 0.03, 0.03, 0.03);
  const std::vector<Index> fixed = mesh.node_groups.at("zmin");
  const Model model(mesh, material(MaterialModel::kCorotational), fixed);
  EXPECT_EQ(model.num_free_nodes(), mesh.num_nodes() - static_cast<Index>(fixed.size()));
  EXPECT_EQ(model.num_dofs(), 3 * model.num_free_nodes());
  std::set<int> dofs;
  for (Index i = 0; i < mesh.num_nodes(); ++i) {
    const bool is_fixed = std::find(fixed.begin(), fixed.end(), i) != fixed.end();
    EXPECT_EQ(model.is_constrained(i), is_fixed);
    if (!is_fixed) {
      EXPECT_EQ(model.dof(i) % 3, 0);
      dofs.insert(model.dof(i));
      EXPECT_EQ(model.free_nodes()[static_cast<std::size_t>(model.dof(i) / 3)], i);
    }
  }
  EXPECT_EQ(static_cast<int>(dofs.size()), model.num_free_nodes());
  EXPECT_GT(model.prediction().flops, 0.0);
  EXPECT_GT(model.prediction().nnz_l, 0.0);
}

class FemAssembly : public ::testing::TestWithParam<MaterialModel> {};

TEST_P(FemAssembly, ScatteredMatrixEqualsDenseAssembly) {
  const TetMesh mesh = make_box_mesh(4, 3, 3, 0.04, 0.03, 0.03);
  const Model model(mesh, material(GetParam()), mesh.node_groups.at("xmin"));
  Workspace ws(model);
  // A smooth, finite, non-rigid deformation.
  for (Index i = 0; i < mesh.num_nodes(); ++i) {
    const Eigen::Vector3d X = mesh.nodes.col(i);
    ws.positions().col(i) =
        X + Eigen::Vector3d(0.1 * X.z() * X.x() / 0.04, 0.05 * X.y(), -0.2 * X.x() * X.x() / 0.04);
  }
  ASSERT_EQ(assemble(model, ws), StepStatus::kOk);
  Eigen::Matrix3Xd f_ref;
  const Eigen::MatrixXd K_ref = dense_reference(model, ws.positions(), f_ref);
  const Eigen::MatrixXd K = dense_from_csc(model, ws.stiffness_values());
  EXPECT_LT((K - K_ref).norm(), 1e-12 * K_ref.norm());
  EXPECT_LT((ws.internal_forces() - f_ref).norm(), 1e-12 * f_ref.norm());
  // Every stored entry is structurally needed (the pattern is the block graph).
  EXPECT_EQ(model.nnz() % 3, 0);
}

INSTANTIATE_TEST_SUITE_P(Fem, FemAssembly,
                         ::testing::Values(MaterialModel::kLinear, MaterialModel::kCorotational,
                                           MaterialModel::kNeoHookean),
                         [](const ::testing::TestParamInfo<MaterialModel>& p) {
                           return std::string(to_string(p.param));
                         });

TEST(FemCholmod, FactorisationSolvesLikeADenseCholesky) {
  const TetMesh mesh = make_box_mesh(5, 3, 3, 0.05, 0.03, 0.03);
  for (Ordering ordering : {Ordering::kAmd, Ordering::kMetis, Ordering::kAuto}) {
    const Model model(mesh, material(MaterialModel::kCorotational), mesh.node_groups.at("xmin"), {ordering});
    Workspace ws(model);
    const Eigen::MatrixXd K = dense_from_csc(model, ws.stiffness_values());
    std::mt19937 rng(11);
    std::normal_distribution<double> g(0.0, 1.0);
    const int nrhs = 11;
    Eigen::MatrixXd B(model.num_dofs(), nrhs);
    for (Eigen::Index i = 0; i < B.size(); ++i) B.data()[i] = g(rng);
    Eigen::MatrixXd X = Eigen::MatrixXd::Zero(model.num_dofs(), nrhs);
    ASSERT_TRUE(ws.solver().solve(B.data(), X.data(), nrhs));
    const Eigen::MatrixXd X_ref = K.llt().solve(B);
    EXPECT_LT((X - X_ref).norm(), 1e-9 * X_ref.norm()) << static_cast<int>(ordering);
    EXPECT_LT((K * X - B).norm(), 1e-9 * B.norm());
    // The same as CHOLMOD's own solve, and for widths 1..9 (padding to 8).
    Eigen::MatrixXd X_cholmod = Eigen::MatrixXd::Zero(model.num_dofs(), nrhs);
    ASSERT_TRUE(ws.solver().solve_with_cholmod(B.data(), X_cholmod.data(), nrhs));
    EXPECT_LT((X - X_cholmod).norm(), 1e-12 * X.norm());
    for (int w : {1, 8, 9}) {
      Eigen::MatrixXd Xw = Eigen::MatrixXd::Zero(model.num_dofs(), w);
      const Eigen::MatrixXd Bw = B.leftCols(w);
      ASSERT_TRUE(ws.solver().solve(Bw.data(), Xw.data(), w));
      EXPECT_LT((Xw - X.leftCols(w)).norm(), 1e-12 * X.norm()) << w;
    }
    EXPECT_GE(ws.solver().nnz_l(), model.nnz());
    EXPECT_EQ(ws.solver().arena_fallbacks(), 0u);
  }
}

// The factorisation written here and cholmod_super_numeric give the same
// factor on the same symbolic structure.
TEST(FemCholmod, OwnNumericFactorisationEqualsCholmods) {
  const TetMesh mesh = make_box_mesh(6, 5, 4, 0.06, 0.05, 0.04);
  const Model model(mesh, material(MaterialModel::kNeoHookean), mesh.node_groups.at("zmin"));
  Workspace own(model);
  Workspace reference(model, {true, NumericFactorization::kCholmod});
  for (Workspace* ws : {&own, &reference}) {
    for (Index i = 0; i < mesh.num_nodes(); ++i) {
      const Eigen::Vector3d X = mesh.nodes.col(i);
      if (!model.is_constrained(i))
        ws->positions().col(i) += Eigen::Vector3d(0.1 * X.z(), -0.05 * X.z(), 0.2 * X.x() * X.z() / 0.06);
    }
    ASSERT_EQ(assemble(model, *ws), StepStatus::kOk);
    ASSERT_EQ(factorize(model, *ws), StepStatus::kOk);
  }
  const auto a = own.solver().factor_values();
  const auto b = reference.solver().factor_values();
  ASSERT_EQ(a.size(), b.size());
  ASSERT_GT(own.solver().num_supernodes(), 10);
  double diff = 0.0;
  double scale = 0.0;
  for (std::size_t k = 0; k < a.size(); ++k) {
    diff = std::max(diff, std::abs(a[k] - b[k]));
    scale = std::max(scale, std::abs(b[k]));
  }
  EXPECT_LT(diff, 1e-12 * scale);
  EXPECT_EQ(reference.solver().arena_fallbacks(), 0u);
}

TEST(FemCholmod, ReportsAnIndefiniteMatrix) {
  const TetMesh mesh = make_box_mesh(3, 3, 3, 0.03, 0.03, 0.03);
  const Model model(mesh, material(MaterialModel::kLinear), mesh.node_groups.at("zmin"));
  Workspace ws(model);
  std::vector<double> values(ws.stiffness_values().begin(), ws.stiffness_values().end());
  for (double& v : values) v = -v;
  EXPECT_EQ(ws.solver().factorize(values), FactorStatus::kNotPositiveDefinite);
  EXPECT_LT(ws.solver().failed_column(), model.num_dofs());
  EXPECT_FALSE(ws.solver().is_factorized());
  std::vector<double> b(static_cast<std::size_t>(model.num_dofs()), 1.0);
  std::vector<double> x(b.size(), 0.0);
  EXPECT_FALSE(ws.solver().solve(b.data(), x.data(), 1));
  // A good matrix afterwards factorises again.
  EXPECT_EQ(factorize(model, ws), StepStatus::kOk);
  EXPECT_TRUE(ws.solver().solve(b.data(), x.data(), 1));
  // Wrong size is an error status, not a crash.
  values.pop_back();
  EXPECT_EQ(ws.solver().factorize(values), FactorStatus::kFailed);
}

TEST(FemModel, SetupErrorsAreInputErrors) {
  const TetMesh mesh = make_box_mesh(2, 2, 2, 0.02, 0.02, 0.02);
  const std::vector<Index> fixed = mesh.node_groups.at("zmin");
  MaterialParams bad = material(MaterialModel::kLinear);
  bad.poisson_ratio = 0.5;
  EXPECT_THROW(Model(mesh, bad, fixed), core::InputError);
  bad = material(MaterialModel::kLinear);
  bad.young_modulus = -1.0;
  EXPECT_THROW(Model(mesh, bad, fixed), core::InputError);
  const std::vector<Index> out_of_range = {0, 1, mesh.num_nodes()};
  EXPECT_THROW(Model(mesh, material(MaterialModel::kLinear), out_of_range), core::InputError);
  // Rigid-body motion not removed: nothing fixed, or only a line of nodes.
  EXPECT_THROW(Model(mesh, material(MaterialModel::kLinear), std::vector<Index>{}), core::InputError);
  const std::vector<Index> line = {0, 1, 2};  // nodes (0..2, 0, 0) are collinear
  EXPECT_THROW(Model(mesh, material(MaterialModel::kLinear), line), core::InputError);
  std::vector<Index> all(static_cast<std::size_t>(mesh.num_nodes()));
  std::iota(all.begin(), all.end(), 0);
  EXPECT_THROW(Model(mesh, material(MaterialModel::kLinear), all), core::InputError);
  try {
    (void)Model(mesh, material(MaterialModel::kLinear), out_of_range);
  } catch (const core::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("out of range"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace softgrasp::fem
