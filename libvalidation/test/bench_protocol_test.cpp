// Small instances of the §5.2 benchmark protocol (bench_protocol.hpp): the
// planner agrees with the exhaustive closed-loop oracle on random forced
// liver targets, single- and dual-arm; the draws are reproducible for a
// seed and independent of the source and of the other trials; CalculiX and
// libfem make the same target from the same forces; the CSV files have the
// documented format.

#include "softgrasp/validation/bench_protocol.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "softgrasp/planner/candidate_compliance.hpp"
#include "softgrasp/sim/refinement.hpp"
#include "softgrasp/test_support/forced_targets.hpp"
#include "softgrasp/validation/calculix.hpp"

namespace softgrasp::validation {
namespace {

using test_support::liver_scene;

BenchOptions quick(int arms, int trials, std::uint64_t seed) {
  BenchOptions o;
  o.arms = arms;
  o.trials = trials;
  o.seed = seed;
  o.loop.max_steps = 30;
  return o;
}

// The liver with only the first `n` candidates (for a dual-arm oracle of
// C(n, 2) closed loops instead of 190).
fem::Scene liver_with_candidates(int n) {
  fem::Scene s = test_support::liver_scene();
  s.candidate_nodes.resize(static_cast<std::size_t>(n));
  return s;
}

// The shipped tissue sheet with its candidates sampled as {auto: 20}, without
// the 2 cm clearance from the clamp: the scene of the stored run in
// docs/bench/planner/session3/ (docs/bench/planner.md).
fem::Scene tissue_without_clearance() {
  const std::filesystem::path dir = std::filesystem::path(SOFTGRASP_SOURCE_DIR) / "config/scenes";
  const std::filesystem::path file = std::filesystem::path(::testing::TempDir()) / "tissue_no_clearance.yaml";
  std::ofstream(file)
      << "name: tissue\nmesh: " << (dir / "tissue.msh").string()
      << "\nmaterial: {model: corotational, young_modulus: 100.0e3, poisson_ratio: 0.3}\n"
         "fixed: {physical_group: fixed_edge}\ncandidates: {auto: 20}\nfeatures: {auto: 75}\n";
  return fem::load_scene(file);
}

Eigen::MatrixXd rest_w_cc(const fem::Scene& scene) {
  std::vector<fem::ConstraintPoint> features;
  for (const fem::Index n : scene.feature_nodes) features.push_back(fem::ConstraintPoint::at_node(n));
  planner::CandidateCompliance c(scene, features);
  EXPECT_EQ(c.compute_at_rest(), fem::StepStatus::kOk);
  return c.w_cc();
}

TEST(BenchProtocol, SingleArmLiverPlannerAgreesWithTheOracle) {
  const fem::Scene& scene = test_support::liver_scene();
  const BenchRun run = run_planner_bench(scene, quick(1, 3, 11));
  ASSERT_EQ(run.trials.size(), 3u);
  for (const BenchTrial& t : run.trials) {
    EXPECT_EQ(t.oracle.size(), 20u);
    EXPECT_EQ(t.planner_ranking.size(), 20u);
    EXPECT_EQ(t.forced.size(), 1u);
    EXPECT_GT(t.max_feature_displacement, 0.003) << "the deformation must be visible";
    // Grasping where the force was put reaches the target closely.
    EXPECT_LT(t.entry(t.forced).terminal_mean_error, 1e-7) << "trial " << t.index;
  }
  const BenchSummary s = summarize(run);
  EXPECT_GE(s.planner_oracle_agreement, 0.66);
  EXPECT_GE(s.planner_regret_within_5pct, 0.66);
  EXPECT_LE(s.planner_regret_median, 1.05);
  EXPECT_GE(s.planner_forced_agreement, 0.66);
  // The planner's terminal error is well below the distance baseline's.
  EXPECT_LE(s.planner_mean_error, s.distance_mean_error);
  EXPECT_GE(s.oracle_reduction_over_distance, s.reduction_over_distance - 1e-12);
}

TEST(BenchProtocol, DualArmOnSixCandidatesPlannerPairIsNearTheOracle) {
  const fem::Scene scene = liver_with_candidates(6);
  const BenchRun run = run_planner_bench(scene, quick(2, 2, 5));
  ASSERT_EQ(run.trials.size(), 2u);
  for (const BenchTrial& t : run.trials) {
    EXPECT_EQ(t.oracle.size(), 15u);
    EXPECT_EQ(t.planner_ranking.size(), 15u);
    ASSERT_EQ(t.forced.size(), 2u);
    EXPECT_LT(t.forced[0], t.forced[1]);
    EXPECT_LE(t.planner_regret(), 1.05)
        << "trial " << t.index << ": planner " << tags_label(t.planner_entry().tags) << ", oracle "
        << tags_label(t.oracle_entry().tags);
    EXPECT_GE(t.distance_regret(), 1.0);
  }
}

TEST(BenchProtocol, SameSeedSameRunDifferentSeedDifferentTargets) {
  const fem::Scene scene = liver_with_candidates(5);
  const BenchRun a = run_planner_bench(scene, quick(1, 2, 42));
  const BenchRun b = run_planner_bench(scene, quick(1, 2, 42));
  ASSERT_EQ(a.trials.size(), b.trials.size());
  for (std::size_t i = 0; i < a.trials.size(); ++i) {
    const BenchTrial& x = a.trials[i];
    const BenchTrial& y = b.trials[i];
    EXPECT_EQ(x.forced, y.forced);
    ASSERT_EQ(x.forces.size(), y.forces.size());
    for (std::size_t k = 0; k < x.forces.size(); ++k) EXPECT_EQ(x.forces[k], y.forces[k]);
    EXPECT_EQ(x.planner_choice, y.planner_choice);
    EXPECT_EQ(x.distance_choice, y.distance_choice);
    EXPECT_EQ(x.oracle_best, y.oracle_best);
    ASSERT_EQ(x.oracle.size(), y.oracle.size());
    for (std::size_t k = 0; k < x.oracle.size(); ++k) {
      EXPECT_EQ(x.oracle[k].terminal_error, y.oracle[k].terminal_error);
      EXPECT_EQ(x.oracle[k].history, y.oracle[k].history);
    }
  }
  std::ostringstream ca, cb;
  write_history_csv(ca, a);
  write_history_csv(cb, b);
  EXPECT_EQ(ca.str(), cb.str());

  const Eigen::MatrixXd w = rest_w_cc(scene);
  const ForcedLoad l42 = draw_forced_load(scene, w, 42, 0, 1, {});
  const ForcedLoad l43 = draw_forced_load(scene, w, 43, 0, 1, {});
  EXPECT_NE(l42.forces[0], l43.forces[0]);
  EXPECT_EQ(l42.forces[0], a.trials[0].forces[0]);
}

TEST(BenchProtocol, DrawsDependOnSeedAndTrialOnlyAndScaleWithTheNodesCompliance) {
  const fem::Scene& scene = test_support::liver_scene();
  const Eigen::MatrixXd w = rest_w_cc(scene);
  const ForceDraw draw;
  const Eigen::Vector3d lo = scene.mesh.nodes.rowwise().minCoeff();
  const Eigen::Vector3d hi = scene.mesh.nodes.rowwise().maxCoeff();
  const double diagonal = (hi - lo).norm();
  for (int i = 0; i < 20; ++i) {
    const ForcedLoad a = draw_forced_load(scene, w, 9, i, 2, draw);
    const ForcedLoad b = draw_forced_load(scene, w, 9, i, 2, draw);
    ASSERT_EQ(a.candidates.size(), 2u);
    EXPECT_NE(a.candidates[0], a.candidates[1]);
    EXPECT_EQ(a.candidates, b.candidates);
    for (std::size_t k = 0; k < 2; ++k) {
      EXPECT_EQ(a.forces[k], b.forces[k]);
      const int c = a.candidates[k];
      const double u = (w.block<3, 3>(3 * c, 3 * c) * a.forces[k]).norm();
      EXPECT_GE(u, draw.min_displacement_fraction * diagonal * (1 - 1e-9));
      EXPECT_LE(u, draw.max_displacement_fraction * diagonal * (1 + 1e-9));
    }
  }
}

TEST(BenchProtocol, CalculixMakesTheSameTargetAsLibfem) {
  if (!validation::calculix_available()) GTEST_SKIP() << "ccx (CalculiX) is not installed";
  const fem::Scene& scene = test_support::liver_scene();
  const Eigen::MatrixXd w = rest_w_cc(scene);
  BenchOptions o = quick(2, 1, 21);
  o.calculix_dir = std::filesystem::path(::testing::TempDir()) / "softgrasp_bench_ccx";
  const ForcedLoad load = draw_forced_load(scene, w, 21, 0, 2, o.forces);
  const planner::FeatureTarget lf = forced_target(scene, load, TargetSource::kLibfem, o, 0);
  const planner::FeatureTarget cx = forced_target(scene, load, TargetSource::kCalculix, o, 0);
  ASSERT_EQ(lf.size(), cx.size());
  const Eigen::VectorXd dl = lf.displacement_stacked();
  const Eigen::VectorXd dc = cx.displacement_stacked();
  EXPECT_GT(dc.lpNorm<Eigen::Infinity>(), 0.003);
  // Same law (Neo-Hookean), mesh and forces: within 1 % of the largest
  // feature displacement (libfem vs ccx agree to 1e-3 in libfem's tests).
  EXPECT_LT((dl - dc).lpNorm<Eigen::Infinity>(), 1e-2 * dc.lpNorm<Eigen::Infinity>());
}

// The benchmark's refined planner is read off the oracle's runs; it must be
// exactly what `plan --refine M` (sim::refine_plan) picks with the same loop.
TEST(BenchProtocol, RefinedChoiceIsWhatRefinePlanPicksWithTheSameLoop) {
  const fem::Scene scene = liver_with_candidates(6);
  const Eigen::MatrixXd w = rest_w_cc(scene);
  BenchOptions o = quick(1, 1, 3);
  o.refine_count = 3;
  for (int index = 0; index < 2; ++index) {
    const ForcedLoad load = draw_forced_load(scene, w, 3, index, 1, o.forces);
    const planner::FeatureTarget target = forced_target(scene, load, TargetSource::kLibfem, o, index);
    const BenchTrial t = evaluate_target(scene, target, load.candidates, o);
    ASSERT_EQ(t.refined_choice.size(), 1u);

    planner::CandidateCompliance compliance(scene, target.constraint_points());
    ASSERT_EQ(compliance.compute_at_rest(), fem::StepStatus::kOk);
    const planner::GraspPlan plan = planner::select_grasps(scene, compliance, target, o.selection);
    sim::RefinementOptions ro;
    ro.count = 3;
    ro.loop = o.loop;
    const sim::RefinedPlan refined = sim::refine_plan(scene, target, plan, ro);
    EXPECT_EQ(refined.chosen.candidates, t.refined_choice) << "target " << index;
    // Never worse than the planner's own choice (it is among the M).
    EXPECT_LE(t.refined_entry().terminal_mean_error, t.planner_entry().terminal_mean_error);
  }
}

// The bound on the nonlinear response halves the drawn forces until every
// feature moves less than it; with no bound the draw is kept as it is.
TEST(BenchProtocol, FeatureMotionBoundHalvesTheForcesUntilTheTargetIsWithinIt) {
  const fem::Scene scene = liver_with_candidates(4);
  const Eigen::MatrixXd w = rest_w_cc(scene);
  const double diagonal =
      (scene.mesh.nodes.rowwise().maxCoeff() - scene.mesh.nodes.rowwise().minCoeff()).norm();
  BenchOptions o = quick(1, 1, 8);
  o.refine_count = 0;
  o.forces.max_feature_motion_fraction = 0.0;
  const BenchRun free = run_planner_bench(scene, o);
  ASSERT_EQ(free.trials.size(), 1u);
  EXPECT_EQ(free.trials[0].motion_cuts, 0);
  EXPECT_TRUE(free.trials[0].refined_choice.empty());
  // A bound at a third of the unbounded target's motion needs at least one cut.
  const double unbounded = free.trials[0].max_feature_displacement;
  o.forces.max_feature_motion_fraction = unbounded / 3.0 / diagonal;
  const BenchRun cut = run_planner_bench(scene, o);
  ASSERT_EQ(cut.trials.size(), 1u);
  const BenchTrial& t = cut.trials[0];
  EXPECT_GE(t.motion_cuts, 1);
  EXPECT_LE(t.max_feature_displacement, unbounded / 3.0);
  EXPECT_EQ(t.forced, free.trials[0].forced);
  const double scale = std::ldexp(1.0, -t.motion_cuts);
  EXPECT_NEAR((t.forces[0] - scale * free.trials[0].forces[0]).norm(), 0.0,
              1e-12 * free.trials[0].forces[0].norm());
  EXPECT_EQ(summarize(cut).motion_cuts, t.motion_cuts);
}

// The adaptive step bound (sim::ClosedLoopOptions::adaptive_step, off by
// default): on tissue target 24 of seed 1 with the candidates above (2.9
// mm of feature motion) the paper's fixed 5 mm bound overshoots from the
// forced node and the loop stalls at e_s ~1e-6 m²; halving the bound when
// e_f rises lets the same grasp go on down (docs/bench/planner.md).
TEST(BenchProtocol, AdaptiveStepBoundStopsTheOvershootOnASmallTissueTarget) {
  const fem::Scene tissue = tissue_without_clearance();
  const Eigen::MatrixXd w = rest_w_cc(tissue);
  const BenchOptions o = quick(1, 1, 1);
  const ForcedLoad load = draw_forced_load(tissue, w, 1, 24, 1, o.forces);
  const planner::FeatureTarget target = forced_target(tissue, load, TargetSource::kLibfem, o, 24);
  const std::vector<fem::Index> grasp{tissue.candidate_nodes[static_cast<std::size_t>(load.candidates[0])]};
  sim::ClosedLoopOptions fixed;
  sim::ClosedLoopOptions adaptive;
  adaptive.adaptive_step = true;
  const sim::ClosedLoopResult a = sim::simulate_closed_loop(tissue, target, grasp, fixed);
  const sim::ClosedLoopResult b = sim::simulate_closed_loop(tissue, target, grasp, adaptive);
  EXPECT_EQ(a.step_bound_cuts, 0);
  EXPECT_GE(b.step_bound_cuts, 1);
  // The fixed bound's loop rose above its best before it stopped; the adaptive one ends far lower.
  EXPECT_GT(a.terminal_error, a.best_error);
  EXPECT_LT(b.terminal_error, 0.1 * a.terminal_error)
      << "fixed " << a.terminal_error << " adaptive " << b.terminal_error;
}

TEST(BenchReport, CsvHasTheHeaderAndOneRowPerTargetWithEveryField) {
  const fem::Scene scene = liver_with_candidates(4);
  const BenchRun run = run_planner_bench(scene, quick(1, 3, 2));
  std::ostringstream out;
  write_bench_csv(out, run);
  std::istringstream in(out.str());
  std::string line;
  std::vector<std::string> lines;
  while (std::getline(in, line)) lines.push_back(line);
  ASSERT_EQ(lines.size(), 4u);
  EXPECT_EQ(lines[0], kBenchCsvHeader);
  const auto fields = [](const std::string& s) { return std::count(s.begin(), s.end(), ',') + 1; };
  EXPECT_EQ(fields(lines[0]), 39);
  for (std::size_t i = 1; i < lines.size(); ++i) {
    EXPECT_EQ(fields(lines[i]), 39) << lines[i];
    EXPECT_EQ(lines[i].rfind(std::to_string(i - 1) + ",libfem,1,", 0), 0u) << lines[i];
  }
  std::ostringstream h;
  write_history_csv(h, run);
  const std::string history = h.str();
  EXPECT_EQ(history.rfind(std::string(kHistoryCsvHeader) + "\n", 0), 0u);
  // Every oracle run's history is there: rows = Σ (steps + 1).
  std::size_t rows = 0;
  for (const BenchTrial& t : run.trials) {
    for (const OracleEntry& e : t.oracle) rows += e.history.size();
  }
  EXPECT_EQ(static_cast<std::size_t>(std::count(history.begin(), history.end(), '\n')), rows + 1);
  const BenchSummary s = summarize(run);
  const nlohmann::json j = nlohmann::json::parse(summary_json(s));
  EXPECT_TRUE(j.contains("reduction_over_distance")) << j.dump();
  EXPECT_EQ(j.at("label"), run.label());
  EXPECT_EQ(j.at("trials"), 3);
  EXPECT_NE(summary_table({s}).find(run.label()), std::string::npos);
}

// A label is any text (it names the scene): quotes and backslashes come out
// escaped, and a figure without data is 0.
TEST(BenchReport, SummaryJsonIsValidForAnyLabel) {
  BenchSummary s;
  s.label = R"(liver "quoted" C:\runs\1)";
  s.planner_mean_error = std::nan("");
  const nlohmann::json j = nlohmann::json::parse(summary_json(s));
  EXPECT_EQ(j.at("label"), s.label);
  EXPECT_EQ(j.at("planner_mean_error_m2"), 0.0);
  const nlohmann::json all = nlohmann::json::parse(summaries_json({s, s}));
  ASSERT_TRUE(all.is_array());
  ASSERT_EQ(all.size(), 2u);
  EXPECT_EQ(all[1].at("label"), s.label);
}

}  // namespace
}  // namespace softgrasp::validation
