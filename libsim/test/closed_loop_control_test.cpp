// The closed-loop simulation (the paper's validation, §5.2): from the grasp
// that made the target the loop converges to a small mean feature error,
// from a far candidate it ends higher; the stopping rule; the controller's
// per-step path allocates nothing; refinement re-ranks by simulation; bad
// inputs are errors.

#include <gtest/gtest.h>

#include "softgrasp/core/error.hpp"
#include "softgrasp/planner/grasp_selection.hpp"
#include "softgrasp/sim/closed_loop.hpp"
#include "softgrasp/sim/refinement.hpp"
#include "softgrasp/test_support/alloc_counter.hpp"
#include "softgrasp/test_support/forced_targets.hpp"

namespace softgrasp::sim {
namespace {

using test_support::forced_target;
using test_support::liver_scene;

const Eigen::Vector3d kLift(0.3, -0.2, 1.5);  // N

// The candidate farthest (at rest) from candidate `c`.
int farthest_from(const fem::Scene& scene, int c) {
  const Eigen::Vector3d p = scene.mesh.nodes.col(scene.candidate_nodes[static_cast<std::size_t>(c)]);
  int best = c;
  double d = -1.0;
  for (int k = 0; k < static_cast<int>(scene.candidate_nodes.size()); ++k) {
    const double dk = (scene.mesh.nodes.col(scene.candidate_nodes[static_cast<std::size_t>(k)]) - p).norm();
    if (dk > d) {
      d = dk;
      best = k;
    }
  }
  return best;
}

ClosedLoopOptions quick_options() {
  ClosedLoopOptions o;
  o.max_steps = 40;
  return o;
}

TEST(ClosedLoopConvergence, CorrectGraspReachesSmallErrorAndFarCandidateEndsHigher) {
  const fem::Scene& scene = test_support::liver_scene();
  const int forced = 9;  // ~1 cm at the loaded node
  const SyntheticTarget t = test_support::forced_target({{forced, kLift}});
  const std::vector<fem::Index> right{scene.candidate_nodes[forced]};
  const int far = farthest_from(scene, forced);
  const std::vector<fem::Index> wrong{scene.candidate_nodes[static_cast<std::size_t>(far)]};

  // World = the controller's law (the target is exactly reachable).
  ClosedLoopOptions same = quick_options();
  same.world_material = fem::MaterialModel::kCorotational;
  const ClosedLoopResult r = simulate_closed_loop(scene, t.target, right, same);
  const ClosedLoopResult w = simulate_closed_loop(scene, t.target, wrong, same);
  ASSERT_NE(r.stop, LoopStop::kWorldFailed) << r.message;
  ASSERT_NE(r.stop, LoopStop::kControllerFailed) << r.message;
  EXPECT_GE(r.steps, 3);
  EXPECT_EQ(r.error_history.size(), static_cast<std::size_t>(r.steps + 1));
  EXPECT_DOUBLE_EQ(r.terminal_mean_error, r.terminal_error / 75.0);
  EXPECT_LT(r.terminal_error, 1e-3 * r.initial_error) << to_string(r.stop) << ": " << r.message;
  EXPECT_LT(r.terminal_mean_error, 1e-8);  // < 0.1 mm rms per feature
  EXPECT_GT(w.terminal_error, 20.0 * r.terminal_error);
  EXPECT_LT(r.chamfer_terminal.distance, 0.2 * r.chamfer_initial.distance);
  EXPECT_FALSE(r.chamfer_against_cloud);
  EXPECT_EQ(r.grasp_tags.size(), 1u);
  EXPECT_EQ(r.grasp_travel.size(), 3);

  // A Neo-Hookean world 20 % stiffer: the controller does not know it, the
  // loop still converges on the feature error.
  ClosedLoopOptions other = quick_options();
  other.world_stiffness_scale = 1.2;
  const ClosedLoopResult n = simulate_closed_loop(scene, t.target, right, other);
  ASSERT_NE(n.stop, LoopStop::kWorldFailed) << n.message;
  EXPECT_LT(n.terminal_error, 0.02 * n.initial_error) << to_string(n.stop) << ": " << n.message;
  const ClosedLoopResult nw = simulate_closed_loop(scene, t.target, wrong, other);
  EXPECT_GT(nw.terminal_error, 5.0 * n.terminal_error);
}

TEST(ClosedLoopConvergence, TwoArmsReachATwoForceTarget) {
  const fem::Scene& scene = test_support::liver_scene();
  const SyntheticTarget t = test_support::forced_target(
      {{2, Eigen::Vector3d(0.0, 0.0, 1.2)}, {13, Eigen::Vector3d(0.4, 0.0, 1.0)}});
  const std::vector<fem::Index> pair{scene.candidate_nodes[2], scene.candidate_nodes[13]};
  ClosedLoopOptions o = quick_options();
  o.world_material = fem::MaterialModel::kCorotational;
  const ClosedLoopResult r = simulate_closed_loop(scene, t.target, pair, o);
  EXPECT_LT(r.terminal_error, 1e-3 * r.initial_error) << to_string(r.stop) << ": " << r.message;
  EXPECT_EQ(r.grasp_travel.size(), 6);
}

TEST(ClosedLoopStopping, StepLimitAndStallAreReported) {
  const fem::Scene& scene = test_support::liver_scene();
  const SyntheticTarget t = test_support::forced_target({{0, kLift}});  // 2.2 cm: several 5 mm steps
  const std::vector<fem::Index> right{scene.candidate_nodes[0]};
  ClosedLoopOptions o;
  o.max_steps = 2;
  const ClosedLoopResult r = simulate_closed_loop(scene, t.target, right, o);
  EXPECT_EQ(r.stop, LoopStop::kMaxSteps);
  EXPECT_EQ(r.steps, 2);
  EXPECT_LT(r.error_history[2], r.error_history[0]);

  // A grasp that cannot help much stalls before the step limit.
  ClosedLoopOptions s;
  s.max_steps = 60;
  s.window = 3;
  s.tolerance = 0.05;
  const std::vector<fem::Index> far{scene.candidate_nodes[static_cast<std::size_t>(farthest_from(scene, 0))]};
  const ClosedLoopResult w = simulate_closed_loop(scene, t.target, far, s);
  EXPECT_EQ(w.stop, LoopStop::kStalled) << w.message;
  EXPECT_LT(w.steps, 60);
}

TEST(ClosedLoopAllocation, ControllerStepAllocatesNothingAfterSetup) {
  const fem::Scene& scene = test_support::liver_scene();
  const SyntheticTarget t = test_support::forced_target({{4, kLift}});
  const std::vector<fem::Index> grasps{scene.candidate_nodes[4], scene.candidate_nodes[11]};
  GraspController controller(scene.mesh, scene.material, scene.fixed_nodes, t.target.constraint_points(),
                             grasps);
  const Eigen::VectorXd goal = t.target.target_stacked();
  Eigen::VectorXd observed = t.target.current_stacked();
  Eigen::Matrix3Xd positions = scene.mesh.nodes;
  {
    softgrasp::test_support::AllocationCounter counter;
    for (int k = 0; k < 4; ++k) {
      ASSERT_EQ(controller.step(observed, goal), ControlStatus::kOk);
      ASSERT_EQ(controller.propagate(), ControlStatus::kOk);
      observed += 0.1 * (goal - observed);
    }
    ASSERT_EQ(controller.step(observed, goal), ControlStatus::kOk);
    ASSERT_EQ(controller.sync(positions), ControlStatus::kOk);
    EXPECT_EQ(counter.allocations(), 0u);
  }
  EXPECT_LE(controller.delta_grasp().cwiseAbs().maxCoeff(), controller.step_bound() * (1.0 + 1e-9));
  EXPECT_GT(controller.grasp_travel().norm(), 0.0);
  EXPECT_EQ(controller.step(Eigen::VectorXd::Zero(3), goal), ControlStatus::kInvalidArgument);
}

TEST(ClosedLoopAllocation, TravelBoundIsRespected) {
  const fem::Scene& scene = test_support::liver_scene();
  const SyntheticTarget t = test_support::forced_target({{0, kLift}});
  ClosedLoopOptions o;
  o.max_steps = 30;
  o.controller.max_travel = 0.005;  // m, a quarter of the 2.2 cm needed
  const ClosedLoopResult r =
      simulate_closed_loop(scene, t.target, std::vector<fem::Index>{scene.candidate_nodes[0]}, o);
  EXPECT_LE(r.grasp_travel.cwiseAbs().maxCoeff(), 0.005 * (1.0 + 1e-9));
  EXPECT_GT(r.terminal_error, 0.01 * r.initial_error);  // the bound keeps it from the target
}

TEST(ClosedLoopErrors, BadInputsAreClearErrors) {
  const fem::Scene& scene = test_support::liver_scene();
  const SyntheticTarget t = test_support::forced_target({{4, kLift}});
  try {
    (void)simulate_closed_loop(scene, t.target, std::vector<fem::Index>{scene.fixed_nodes[0]});
    ADD_FAILURE() << "no error for a fixed grasp node";
  } catch (const core::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("fixed node"), std::string::npos) << e.what();
  }
  EXPECT_THROW((void)simulate_closed_loop(scene, t.target, std::vector<fem::Index>{}), core::InputError);
  const std::vector<fem::Index> twice{scene.candidate_nodes[1], scene.candidate_nodes[1]};
  EXPECT_THROW((void)simulate_closed_loop(scene, t.target, twice), core::InputError);
  ClosedLoopOptions o;
  o.max_steps = 0;
  EXPECT_THROW(
      (void)simulate_closed_loop(scene, t.target, std::vector<fem::Index>{scene.candidate_nodes[1]}, o),
      core::InputError);
  o = {};
  o.controller.step_bound = -1.0;
  EXPECT_THROW(
      (void)simulate_closed_loop(scene, t.target, std::vector<fem::Index>{scene.candidate_nodes[1]}, o),
      core::InputError);
}

TEST(ClosedLoopRefinement, ReRanksTheBestCandidatesBySimulation) {
  const fem::Scene& scene = test_support::liver_scene();
  const SyntheticTarget t = test_support::forced_target({{9, kLift}});
  const planner::GraspPlan plan = planner::plan_grasps(scene, t.target, {});
  RefinementOptions ro;
  ro.count = 3;
  ro.loop.max_steps = 25;
  int calls = 0;
  const RefinedPlan refined = refine_plan(scene, t.target, plan, ro, nullptr, [&](int done, int total) {
    ++calls;
    EXPECT_EQ(total, 3);
    EXPECT_EQ(done, calls);
  });
  EXPECT_EQ(calls, 3);
  ASSERT_EQ(refined.entries.size(), 3u);
  for (std::size_t i = 1; i < refined.entries.size(); ++i) {
    EXPECT_LE(refined.entries[i - 1].simulated_error, refined.entries[i].simulated_error);
  }
  EXPECT_EQ(refined.chosen.candidates, std::vector<int>{9});
  EXPECT_EQ(refined.entries.front().selection_rank, 0);
  ro.count = 0;
  EXPECT_THROW((void)refine_plan(scene, t.target, plan, ro), core::InputError);
}

}  // namespace
}  // namespace softgrasp::sim
