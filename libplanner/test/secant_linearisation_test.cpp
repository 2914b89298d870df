// The secant linearisation of the selection (grasp_selection.hpp,
// target_configuration.hpp): the estimate of the target configuration, the
// secant compliance, the fallback to rest, and the thin-sheet dual-arm
// targets the rest linearisation mis-ranks (docs/bench/planner.md).

#include <gtest/gtest.h>

#include <filesystem>

#include "softgrasp/planner/candidate_compliance.hpp"
#include "softgrasp/planner/grasp_selection.hpp"
#include "softgrasp/planner/target_configuration.hpp"
#include "softgrasp/test_support/forced_targets.hpp"
#include "softgrasp/validation/bench_protocol.hpp"

namespace softgrasp::planner {
namespace {

using test_support::liver_scene;

FeatureTarget liver_target() {
  const fem::Scene& scene = test_support::liver_scene();
  fem::MaterialParams nh = scene.material;
  nh.model = fem::MaterialModel::kNeoHookean;
  return test_support::forced_target(
             {{3, Eigen::Vector3d(0.0, 0.0, 4.0)}, {11, Eigen::Vector3d(2.0, -1.0, 0.0)}}, &nh)
      .target;
}

TEST(TargetConfiguration, KeyPointTargetPutsEveryFeatureOnItsTarget) {
  const fem::Scene& scene = test_support::liver_scene();
  const FeatureTarget target = liver_target();
  ASSERT_GT(target.max_displacement(), 0.003);
  const TargetConfiguration c = estimate_target_configuration(scene, target);
  ASSERT_TRUE(c.converged) << c.message;
  EXPECT_FALSE(c.from_registration);
  EXPECT_EQ(c.prescribed_nodes, target.size());
  for (const FeaturePoint& f : target.features) {
    EXPECT_LT((f.point.position(c.positions) - f.target).norm(), 1e-9);
  }
  for (const fem::Index i : scene.fixed_nodes) EXPECT_EQ(c.positions.col(i), scene.mesh.nodes.col(i));
  // Something besides the features moved: the rest is solved, not copied.
  EXPECT_GT((c.positions - scene.mesh.nodes).colwise().norm().maxCoeff(), 0.003);
}

TEST(TargetConfiguration, RegisteredTargetIsTakenAsItIs) {
  const fem::Scene& scene = test_support::liver_scene();
  FeatureTarget target = liver_target();
  target.registered_positions = scene.mesh.nodes;
  target.registered_positions.row(2).array() += 0.001;
  const TargetConfiguration c = estimate_target_configuration(scene, target);
  EXPECT_TRUE(c.converged);
  EXPECT_TRUE(c.from_registration);
  EXPECT_EQ(c.positions, target.registered_positions);
}

TEST(CandidateCompliance, SecantIsTheMeanOfTheRestAndTargetCompliances) {
  const fem::Scene& scene = test_support::liver_scene();
  const FeatureTarget target = liver_target();
  const TargetConfiguration c = estimate_target_configuration(scene, target);
  ASSERT_TRUE(c.converged);
  CandidateCompliance w(scene, target.constraint_points());
  ASSERT_EQ(w.compute(c.positions), fem::StepStatus::kOk);
  const Eigen::MatrixXd fc_target = w.w_fc(), cc_target = w.w_cc();
  ASSERT_EQ(w.compute_at_rest(), fem::StepStatus::kOk);
  const Eigen::MatrixXd fc_rest = w.w_fc(), cc_rest = w.w_cc();
  EXPECT_GT((fc_target - fc_rest).norm(), 1e-3 * fc_rest.norm()) << "the deformation must change W";
  ASSERT_EQ(w.compute_secant(c.positions), fem::StepStatus::kOk);
  EXPECT_TRUE(w.is_secant());
  EXPECT_LT((w.w_fc() - 0.5 * (fc_rest + fc_target)).norm(), 1e-12 * fc_rest.norm());
  EXPECT_LT((w.w_cc() - 0.5 * (cc_rest + cc_target)).norm(), 1e-12 * cc_rest.norm());
  EXPECT_EQ(w.positions(), scene.mesh.nodes);
  ASSERT_EQ(w.compute_at_rest(), fem::StepStatus::kOk);
  EXPECT_FALSE(w.is_secant());
  EXPECT_EQ(w.w_fc(), fc_rest);
}

// A target no configuration of the model reaches (one feature pushed 1 m
// through the organ) cannot be estimated: the plan falls back to rest and
// says so, it does not fail or plan on a bad W.
TEST(Linearise, FallsBackToRestWithANoteWhenTheEstimateFails) {
  const fem::Scene& scene = test_support::liver_scene();
  FeatureTarget target = liver_target();
  target.features[0].target += Eigen::Vector3d(0.0, 0.0, -1.0);
  SelectionOptions so;
  so.linearisation = Linearisation::kSecant;
  so.target_configuration.load_steps = 1;
  CandidateCompliance w(scene, target.constraint_points());
  const LinearisationReport r = linearise(scene, w, target, so);
  EXPECT_EQ(r.status, fem::StepStatus::kOk);
  EXPECT_EQ(r.used, Linearisation::kRest);
  EXPECT_FALSE(r.configuration.converged);
  EXPECT_NE(r.note.find("linearised at rest"), std::string::npos) << r.note;
  EXPECT_FALSE(w.is_secant());
  const GraspPlan plan = plan_grasps(scene, target, so);
  EXPECT_EQ(plan.linearisation, Linearisation::kRest);
  ASSERT_FALSE(plan.notes.empty());
  EXPECT_NE(plan.notes.back().find("linearised at rest"), std::string::npos);
}

TEST(Linearise, ParsesItsNames) {
  EXPECT_EQ(parse_linearisation("rest"), Linearisation::kRest);
  EXPECT_EQ(parse_linearisation("secant"), Linearisation::kSecant);
  EXPECT_EQ(parse_linearisation("tangent"), std::nullopt);
  EXPECT_EQ(to_string(Linearisation::kSecant), "secant");
}

// Dual-arm benchmark targets 4, 16 and 27 of seed 1 on the shipped tissue
// sheet (libfem): the forced pair's closed loop converges (the oracle's
// best), the rest linearisation ranks it 8th, 12th and 28th
// (docs/bench/planner.md), the secant one first.
TEST(SecantPlanner, FindsTheForcedPairOnThinSheetTargetsTheRestLinearisationMisranks) {
  const fem::Scene tissue =
      fem::load_scene(std::filesystem::path(SOFTGRASP_SOURCE_DIR) / "config/scenes/tissue.yaml");
  std::vector<fem::ConstraintPoint> features;
  for (const fem::Index n : tissue.feature_nodes) features.push_back(fem::ConstraintPoint::at_node(n));
  CandidateCompliance rest(tissue, features);
  ASSERT_EQ(rest.compute_at_rest(), fem::StepStatus::kOk);
  validation::BenchOptions o;
  o.arms = 2;
  for (const int index : {4, 16, 27}) {
    const validation::BenchTarget made = validation::make_bench_target(tissue, rest.w_cc(), o, index);
    std::vector<int> forced = made.load.candidates;
    std::sort(forced.begin(), forced.end());
    SelectionOptions so;
    so.arms = 2;
    const GraspPlan at_rest = plan_grasps(tissue, made.target, so);
    so.linearisation = Linearisation::kSecant;
    const GraspPlan secant = plan_grasps(tissue, made.target, so);
    EXPECT_EQ(secant.linearisation, Linearisation::kSecant);
    EXPECT_EQ(secant.chosen.candidates, forced) << "target " << index;
    EXPECT_NE(at_rest.chosen.candidates, forced) << "target " << index << " (why the secant exists)";
    EXPECT_GT(secant.timing.target_configuration_ms, 0.0);
  }
}

}  // namespace
}  // namespace softgrasp::planner
