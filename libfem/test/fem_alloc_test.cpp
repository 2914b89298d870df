// The per-step path allocates nothing after setup: the corotational update,
// refactorisation, compliance solves and Jacobian (control_step), the eq. 9
// update, and the pieces separately (so a regression names its culprit).

#include <gtest/gtest.h>

#include "fem_test_util.hpp"
#include "softgrasp/fem/compliance.hpp"
#include "softgrasp/fem/fem_step.hpp"
#include "softgrasp/fem/mesh_generators.hpp"
#include "softgrasp/fem/von_mises.hpp"
#include "softgrasp/test_support/alloc_counter.hpp"

namespace softgrasp::fem {
namespace {

struct Scene {
  TetMesh mesh;
  std::vector<Index> fixed;
  std::vector<ConstraintPoint> features;
  std::vector<ConstraintPoint> grasps;
};

// A box fixed at the bottom; 20 grasp candidates and 75 features on the top
// and sides (nodes and barycentric points).
Scene box_scene() {
  Scene s;
  s.mesh = make_box_mesh(10, 8, 5, 0.10, 0.08, 0.05);  // 2400 tets
  s.fixed = s.mesh.node_groups.at("zmin");
  const std::vector<Index>& top = s.mesh.node_groups.at("zmax");
  for (std::size_t k = 0; k < 20; ++k)
    s.grasps.push_back(ConstraintPoint::at_node(top[(k * 37) % top.size()]));
  const std::vector<Index>& side = s.mesh.node_groups.at("xmax");
  for (std::size_t k = 0; k < 60; ++k)
    s.features.push_back(ConstraintPoint::at_node(side[(k * 7) % side.size()]));
  for (std::size_t k = 0; k < 15; ++k) {
    ConstraintPoint p;
    p.nodes = {top[k], top[k + 1], top[k + 12]};
    p.weights = {0.2, 0.3, 0.5};
    s.features.push_back(p);
  }
  return s;
}

struct AllocCase {
  MaterialModel law;
  bool full_response;
};

class FemAllocation : public ::testing::TestWithParam<AllocCase> {};

TEST_P(FemAllocation, ControlStepAndUpdateAllocateNothing) {
  const Scene s = box_scene();
  MaterialParams m;
  m.model = GetParam().law;
  const Model model(s.mesh, m, s.fixed);
  Workspace ws(model);
  Compliance c(model, ws, s.features, s.grasps, {GetParam().full_response});
  ASSERT_EQ(control_step(model, ws, c), StepStatus::kOk);  // (setup is allowed to allocate)
  Eigen::VectorXd dd = Eigen::VectorXd::Zero(3 * c.num_grasps());
  dd[2] = 1e-3;
  dd[5] = -5e-4;
  Eigen::VectorXd feature_pos(3 * c.num_features());
  std::vector<double> vm(static_cast<std::size_t>(model.num_tets()));

  {
    softgrasp::test_support::AllocationCounter counter;
    for (int step = 0; step < 3; ++step) {
      ASSERT_EQ(control_step(model, ws, c), StepStatus::kOk);
      ASSERT_EQ(c.apply_grasp_displacement(model, ws, dd), StepStatus::kOk);
      ASSERT_EQ(c.apply_force_increment(model, ws, c.last_force_increment()), StepStatus::kOk);
      c.feature_positions(ws, feature_pos);
    }
    ASSERT_TRUE(von_mises_stress(model, ws, vm));
    EXPECT_EQ(counter.allocations(), 0u);
  }
  // Stage by stage.
  {
    softgrasp::test_support::AllocationCounter counter;
    ASSERT_EQ(assemble(model, ws), StepStatus::kOk);
    EXPECT_EQ(counter.allocations(), 0u) << "assemble";
  }
  {
    softgrasp::test_support::AllocationCounter counter;
    ASSERT_EQ(factorize(model, ws), StepStatus::kOk);
    EXPECT_EQ(counter.allocations(), 0u) << "factorize";
  }
  {
    softgrasp::test_support::AllocationCounter counter;
    ASSERT_EQ(c.compute(model, ws), StepStatus::kOk);
    EXPECT_EQ(counter.allocations(), 0u) << "compliance";
  }
  EXPECT_EQ(ws.solver().arena_fallbacks(), 0u);
  // The counter itself works (this test can fail).
  {
    softgrasp::test_support::AllocationCounter counter;
    std::vector<double> v(100);
    EXPECT_GT(counter.allocations(), 0u);
  }
}

INSTANTIATE_TEST_SUITE_P(Fem, FemAllocation,
                         ::testing::Values(AllocCase{MaterialModel::kLinear, true},
                                           AllocCase{MaterialModel::kCorotational, true},
                                           AllocCase{MaterialModel::kCorotational, false},
                                           AllocCase{MaterialModel::kNeoHookean, true}),
                         [](const ::testing::TestParamInfo<AllocCase>& p) {
                           return std::string(to_string(p.param.law)) +
                                  (p.param.full_response ? "" : "_partial");
                         });

}  // namespace
}  // namespace softgrasp::fem
