// The distance baseline as defined (docs/planner.md): k = 1, the candidate
// with the largest displacement (of its nearest feature point, or the
// registered displacement at the node); k = 2, the candidates nearest the
// two largest-displacement feature points. And bad selection inputs.

#include <gtest/gtest.h>

#include <algorithm>
#include <limits>

#include "softgrasp/core/error.hpp"
#include "softgrasp/core/spelling.hpp"
#include "softgrasp/planner/candidate_compliance.hpp"
#include "softgrasp/planner/grasp_selection.hpp"
#include "softgrasp/sim/closed_loop.hpp"
#include "softgrasp/test_support/forced_targets.hpp"

namespace softgrasp::planner {
namespace {

using test_support::forced_target;
using test_support::liver_scene;

int nearest_candidate(const fem::Scene& scene, const Eigen::Vector3d& p, int skip = -1) {
  int best = -1;
  double d = std::numeric_limits<double>::infinity();
  for (int c = 0; c < static_cast<int>(scene.candidate_nodes.size()); ++c) {
    if (c == skip) continue;
    const double dc = (scene.mesh.nodes.col(scene.candidate_nodes[static_cast<std::size_t>(c)]) - p).norm();
    if (dc < d) {
      d = dc;
      best = c;
    }
  }
  return best;
}

// Three key-point-like features with displacements 3, 2 and 1 cm.
FeatureTarget three_features(const fem::Scene& scene, std::vector<fem::Index>& nodes) {
  nodes = {scene.feature_nodes[10], scene.feature_nodes[40], scene.feature_nodes[70]};
  Eigen::Matrix3Xd goal = scene.mesh.nodes;
  goal.col(nodes[0]) += Eigen::Vector3d(0.0, 0.0, 0.03);
  goal.col(nodes[1]) += Eigen::Vector3d(0.02, 0.0, 0.0);
  goal.col(nodes[2]) += Eigen::Vector3d(0.0, 0.01, 0.0);
  return sim::node_target(scene, nodes, scene.mesh.nodes, goal, "three key points");
}

TEST(SelectionDistance, SingleArmTakesTheLargestNearestFeatureDisplacement) {
  const fem::Scene& scene = test_support::liver_scene();
  std::vector<fem::Index> nodes;
  const FeatureTarget t = three_features(scene, nodes);
  DistanceDisplacement used{};
  const std::vector<double> disp =
      candidate_displacements(scene, scene.candidate_nodes, t, scene.mesh.nodes, &used);
  EXPECT_EQ(used, DistanceDisplacement::kNearestFeature);
  // By definition: each candidate's displacement is its nearest feature's.
  int expected = 0;
  for (int c = 0; c < 20; ++c) {
    const Eigen::Vector3d p = scene.mesh.nodes.col(scene.candidate_nodes[static_cast<std::size_t>(c)]);
    int nf = 0;
    for (int f = 1; f < 3; ++f) {
      if ((t.features[static_cast<std::size_t>(f)].current - p).norm() <
          (t.features[static_cast<std::size_t>(nf)].current - p).norm()) {
        nf = f;
      }
    }
    EXPECT_DOUBLE_EQ(disp[static_cast<std::size_t>(c)],
                     t.features[static_cast<std::size_t>(nf)].displacement().norm());
    if (disp[static_cast<std::size_t>(c)] > disp[static_cast<std::size_t>(expected)]) expected = c;
  }
  SelectionOptions o;
  o.method = GraspMethod::kDistance;
  const GraspPlan plan = plan_grasps(scene, t, o);
  EXPECT_EQ(plan.method, GraspMethod::kDistance);
  ASSERT_EQ(plan.chosen.candidates.size(), 1u);
  EXPECT_EQ(plan.chosen.candidates[0], expected);
  ASSERT_EQ(plan.ranking.size(), 20u);
  EXPECT_EQ(plan.ranking.front().candidates, plan.chosen.candidates);
  for (std::size_t i = 1; i < plan.ranking.size(); ++i)
    EXPECT_GE(plan.ranking[i - 1].score, plan.ranking[i].score);
  // Its predicted error is the exact linear one of that candidate.
  SelectionOptions exact;
  const GraspPlan ex = plan_grasps(scene, t, exact);
  for (const RankedGrasp& r : ex.ranking) {
    if (r.candidates == plan.chosen.candidates) {
      EXPECT_NEAR(r.predicted_error, plan.chosen.predicted_error, 1e-15);
    }
  }
}

TEST(SelectionDistance, DualArmTakesTheCandidatesNearestTheTwoLargestDisplacements) {
  const fem::Scene& scene = test_support::liver_scene();
  std::vector<fem::Index> nodes;
  const FeatureTarget t = three_features(scene, nodes);
  const int a = nearest_candidate(scene, scene.mesh.nodes.col(nodes[0]));
  int b = nearest_candidate(scene, scene.mesh.nodes.col(nodes[1]));
  if (b == a) b = nearest_candidate(scene, scene.mesh.nodes.col(nodes[2]));
  ASSERT_NE(a, b);
  SelectionOptions o;
  o.method = GraspMethod::kDistance;
  o.arms = 2;
  const GraspPlan plan = plan_grasps(scene, t, o);
  EXPECT_EQ(plan.chosen.candidates, (std::vector<int>{std::min(a, b), std::max(a, b)}));
  EXPECT_EQ(plan.ranking.size(), 190u);
  EXPECT_EQ(plan.ranking.front().candidates, plan.chosen.candidates);
}

TEST(SelectionDistance, RegisteredTargetsUseTheNodeDisplacement) {
  const fem::Scene& scene = test_support::liver_scene();
  sim::SyntheticTarget s = test_support::forced_target({{7, Eigen::Vector3d(0.0, 0.0, 1.5)}});
  s.target.registered_positions = s.deformed;  // as an IOS target carries
  DistanceDisplacement used{};
  const std::vector<double> disp =
      candidate_displacements(scene, scene.candidate_nodes, s.target, scene.mesh.nodes, &used);
  EXPECT_EQ(used, DistanceDisplacement::kRegisteredNode);
  for (int c = 0; c < 20; ++c) {
    const fem::Index n = scene.candidate_nodes[static_cast<std::size_t>(c)];
    EXPECT_DOUBLE_EQ(disp[static_cast<std::size_t>(c)], (s.deformed.col(n) - scene.mesh.nodes.col(n)).norm());
  }
  // The choice is the candidate that moves most — which here is not the
  // loaded one (7, 5 mm) but the tip of the left lobe (18) it levers up:
  // the baseline's blind spot (the paper's §5.2 point).
  const int argmax = static_cast<int>(std::max_element(disp.begin(), disp.end()) - disp.begin());
  SelectionOptions o;
  o.method = GraspMethod::kDistance;
  EXPECT_EQ(plan_grasps(scene, s.target, o).chosen.candidates, std::vector<int>{argmax});
  SelectionOptions exact;
  EXPECT_EQ(plan_grasps(scene, s.target, exact).chosen.candidates, std::vector<int>{7});
}

TEST(SelectionErrors, BadInputsAreClearErrors) {
  const fem::Scene& scene = test_support::liver_scene();
  const sim::SyntheticTarget t = test_support::forced_target({{4, Eigen::Vector3d(0.0, 0.0, 1.0)}});
  const auto expect_error = [&](const SelectionOptions& o, const std::string& needle) {
    try {
      (void)plan_grasps(scene, t.target, o);
      ADD_FAILURE() << "no error for " << needle;
    } catch (const core::InputError& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  };
  SelectionOptions o;
  o.arms = 0;
  expect_error(o, "arms: expected 1 <= K <= 20");
  o.arms = 21;
  expect_error(o, "got 21");
  o.arms = 1;
  o.force_bound = -1.0;
  expect_error(o, "force_bound");
  o.force_bound = 0.0;
  o.method = GraspMethod::kExact;
  o.arms = 2;
  o.max_enumeration = 100;
  expect_error(o, "use method sparse");

  // Unknown names: no method, and the message every reader gives lists the names.
  EXPECT_EQ(parse_grasp_method("bogus"), std::nullopt);
  EXPECT_NE(
      core::not_a_choice("bogus", kGraspMethodNames).find("expected auto, exact, sparse, paper or distance"),
      std::string::npos);
  EXPECT_EQ(parse_grasp_method("paper"), GraspMethod::kPaper);
  EXPECT_EQ(parse_grasp_method("automatic"), GraspMethod::kAutomatic);
  for (const std::string_view name : kGraspMethodNames) EXPECT_EQ(to_string(*parse_grasp_method(name)), name);

  // Candidates on a fixed node.
  const std::vector<fem::Index> bad{scene.candidate_nodes[0], scene.fixed_nodes[0]};
  try {
    CandidateCompliance cc(scene, t.target.constraint_points(), bad);
    ADD_FAILURE() << "no error for a fixed candidate";
  } catch (const core::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("fixed node"), std::string::npos) << e.what();
  }
  // Fewer features than arms.
  FeatureTarget one = t.target;
  one.features.resize(1);
  SelectionOptions two;
  two.arms = 2;
  EXPECT_THROW((void)plan_grasps(scene, one, two), core::InputError);
}

TEST(SelectionErrors, GraspTagsAreParsedAndChecked) {
  const fem::Scene& scene = test_support::liver_scene();
  const fem::Tag c0 = scene.mesh.node_tags[static_cast<std::size_t>(scene.candidate_nodes[0])];
  const fem::Tag c1 = scene.mesh.node_tags[static_cast<std::size_t>(scene.candidate_nodes[1])];
  const fem::Tag fixed = scene.mesh.node_tags[static_cast<std::size_t>(scene.fixed_nodes[0])];
  EXPECT_EQ(sim::parse_grasp_tags(scene, std::to_string(c0)),
            std::vector<fem::Index>{scene.candidate_nodes[0]});
  EXPECT_EQ(sim::parse_grasp_tags(scene, std::to_string(c0) + "," + std::to_string(c1)),
            (std::vector<fem::Index>{scene.candidate_nodes[0], scene.candidate_nodes[1]}));
  EXPECT_THROW((void)sim::parse_grasp_tags(scene, "abc"), core::InputError);
  EXPECT_THROW((void)sim::parse_grasp_tags(scene, "999999"), core::InputError);
  EXPECT_THROW((void)sim::parse_grasp_tags(scene, std::to_string(c0) + "," + std::to_string(c0)),
               core::InputError);
  try {
    (void)sim::parse_grasp_tags(scene, std::to_string(fixed));
    ADD_FAILURE();
  } catch (const core::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("fixed node"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace softgrasp::planner
