// Grasp selection on the liver: synthetic targets made by forward FEM with
// a force on one (two) candidate node(s) are planned back to that node
// (pair) by the exact, sparse and paper methods; rankings cover every
// candidate (pair); the force bound holds; one factorisation serves every
// subset (W_fS is a column block of W_fc).

#include <gtest/gtest.h>

#include <algorithm>
#include <set>

#include "softgrasp/fem/compliance.hpp"
#include "softgrasp/fem/fem_step.hpp"
#include "softgrasp/planner/candidate_compliance.hpp"
#include "softgrasp/planner/grasp_selection.hpp"
#include "softgrasp/test_support/forced_targets.hpp"

namespace softgrasp::planner {
namespace {

using test_support::forced_target;
using test_support::liver_scene;

const Eigen::Vector3d kLift(0.3, -0.2, 1.5);  // N

TEST(SelectionCompliance, SubsetIsAColumnBlockOfTheFullCompliance) {
  const fem::Scene& scene = test_support::liver_scene();
  const sim::SyntheticTarget t = test_support::forced_target({{4, kLift}});
  CandidateCompliance cc(scene, t.target.constraint_points());
  ASSERT_EQ(cc.compute_at_rest(), fem::StepStatus::kOk);
  ASSERT_EQ(cc.num_candidates(), 20);
  ASSERT_EQ(cc.w_fc().rows(), 3 * 75);
  ASSERT_EQ(cc.w_fc().cols(), 3 * 20);
  ASSERT_EQ(cc.w_cc().rows(), 3 * 20);

  // A Compliance built for candidates {3, 11} alone.
  const fem::Model model(scene.mesh, scene.material, scene.fixed_nodes);
  fem::Workspace ws(model);
  fem::Compliance c(model, ws, t.target.constraint_points(),
                    {fem::ConstraintPoint::at_node(scene.candidate_nodes[3]),
                     fem::ConstraintPoint::at_node(scene.candidate_nodes[11])});
  ASSERT_EQ(fem::control_step(model, ws, c), fem::StepStatus::kOk);
  const double scale = cc.w_fc().cwiseAbs().maxCoeff();
  EXPECT_LT((c.w_fg().leftCols<3>() - cc.w_fc().middleCols<3>(9)).cwiseAbs().maxCoeff(), 1e-10 * scale);
  EXPECT_LT((c.w_fg().rightCols<3>() - cc.w_fc().middleCols<3>(33)).cwiseAbs().maxCoeff(), 1e-10 * scale);
  EXPECT_LT((c.w_gg().topRightCorner<3, 3>() - cc.w_cc().block<3, 3>(9, 33)).cwiseAbs().maxCoeff(),
            1e-10 * scale);
  // W_cc symmetric.
  EXPECT_LT((cc.w_cc() - cc.w_cc().transpose()).cwiseAbs().maxCoeff(), 1e-10 * scale);
}

class SelectionSingle : public ::testing::TestWithParam<int> {};

TEST_P(SelectionSingle, ForcedCandidateIsPlannedBackByExactSparseAndPaper) {
  const int forced = GetParam();
  const fem::Scene& scene = test_support::liver_scene();
  const sim::SyntheticTarget t = test_support::forced_target({{forced, kLift}});
  for (const GraspMethod m : {GraspMethod::kExact, GraspMethod::kSparse, GraspMethod::kPaper}) {
    SCOPED_TRACE(std::string(to_string(m)));
    SelectionOptions o;
    o.method = m;
    const GraspPlan plan = plan_grasps(scene, t.target, o);
    EXPECT_EQ(plan.method, m);
    ASSERT_EQ(plan.chosen.candidates.size(), 1u);
    EXPECT_EQ(plan.chosen.candidates[0], forced);
    EXPECT_EQ(plan.chosen.nodes[0], scene.candidate_nodes[static_cast<std::size_t>(forced)]);
    EXPECT_EQ(plan.chosen.tags[0], scene.mesh.node_tags[static_cast<std::size_t>(plan.chosen.nodes[0])]);
    // The linear model explains most of a moderately nonlinear target.
    EXPECT_LT(plan.chosen.predicted_error, 0.05 * plan.initial_error);
    // Ranking: every candidate once, best first, the choice on top.
    ASSERT_EQ(plan.ranking.size(), 20u);
    std::set<int> seen;
    for (const RankedGrasp& r : plan.ranking) seen.insert(r.candidates.at(0));
    EXPECT_EQ(seen.size(), 20u);
    EXPECT_EQ(plan.ranking.front().candidates, plan.chosen.candidates);
    EXPECT_DOUBLE_EQ(plan.ranking.front().predicted_error, plan.chosen.predicted_error);
    if (m == GraspMethod::kExact) {
      for (std::size_t i = 1; i < plan.ranking.size(); ++i) {
        EXPECT_LE(plan.ranking[i - 1].predicted_error, plan.ranking[i].predicted_error);
      }
    }
    if (m == GraspMethod::kPaper) {
      for (std::size_t i = 1; i < plan.ranking.size(); ++i)
        EXPECT_GE(plan.ranking[i - 1].score, plan.ranking[i].score);
    }
    // The fitted force is close to the one that made the target (the lobe
    // tip, candidate 0, deforms most nonlinearly: 2.2 cm).
    EXPECT_LT((plan.delta_lambda - kLift).norm(), (forced == 0 ? 0.6 : 0.2) * kLift.norm())
        << plan.delta_lambda.transpose();
    EXPECT_EQ(plan.predicted_features.size(), 3 * 75);
    EXPECT_GT(plan.timing.planning_ms, 0.0);
  }
}

INSTANTIATE_TEST_SUITE_P(Liver, SelectionSingle, ::testing::Values(0, 4, 9, 15));

TEST(SelectionPair, TwoForcedCandidatesArePlannedBackAsAPair) {
  const fem::Scene& scene = test_support::liver_scene();
  const sim::SyntheticTarget t = test_support::forced_target(
      {{2, Eigen::Vector3d(0.0, 0.0, 1.2)}, {13, Eigen::Vector3d(0.4, 0.0, 1.0)}});
  for (const GraspMethod m : {GraspMethod::kExact, GraspMethod::kSparse, GraspMethod::kPaper}) {
    SCOPED_TRACE(std::string(to_string(m)));
    SelectionOptions o;
    o.arms = 2;
    o.method = m;
    const GraspPlan plan = plan_grasps(scene, t.target, o);
    EXPECT_EQ(plan.chosen.candidates, (std::vector<int>{2, 13}));
    ASSERT_EQ(plan.ranking.size(), 190u);
    std::set<std::vector<int>> pairs;
    for (const RankedGrasp& r : plan.ranking) {
      ASSERT_EQ(r.candidates.size(), 2u);
      EXPECT_LT(r.candidates[0], r.candidates[1]);
      pairs.insert(r.candidates);
    }
    EXPECT_EQ(pairs.size(), 190u);
    EXPECT_EQ(plan.ranking.front().candidates, plan.chosen.candidates);
    EXPECT_EQ(plan.delta_lambda.size(), 6);
  }
}

TEST(SelectionBound, ForceBoundHoldsAndCostsAccuracy) {
  const fem::Scene& scene = test_support::liver_scene();
  const sim::SyntheticTarget t = test_support::forced_target({{4, kLift}});
  const GraspPlan free_plan = plan_grasps(scene, t.target, {});
  for (const GraspMethod m : {GraspMethod::kExact, GraspMethod::kPaper}) {
    SCOPED_TRACE(std::string(to_string(m)));
    SelectionOptions o;
    o.method = m;
    o.force_bound = 0.5;  // N, below the 1.5 N that made the target
    const GraspPlan plan = plan_grasps(scene, t.target, o);
    EXPECT_LE(plan.delta_lambda.cwiseAbs().maxCoeff(), 0.5 + 1e-9);
    EXPECT_GT(plan.chosen.predicted_error, free_plan.chosen.predicted_error);
    EXPECT_LT(plan.chosen.predicted_error, plan.initial_error);
  }
}

TEST(SelectionAutomatic, ResolvesToExactForSmallProblems) {
  const fem::Scene& scene = test_support::liver_scene();
  const sim::SyntheticTarget t = test_support::forced_target({{9, kLift}});
  const GraspPlan plan = plan_grasps(scene, t.target, {});
  EXPECT_EQ(plan.method, GraspMethod::kExact);
  SelectionOptions o;
  o.method = GraspMethod::kAutomatic;
  o.max_enumeration = 10;
  const GraspPlan sparse = plan_grasps(scene, t.target, o);
  EXPECT_EQ(sparse.method, GraspMethod::kSparse);
  EXPECT_EQ(sparse.chosen.candidates, plan.chosen.candidates);
}

}  // namespace
}  // namespace softgrasp::planner
