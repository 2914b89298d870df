// The §5.2 protocol (bench_protocol.hpp): planner, distance baseline and the
// exhaustive closed-loop oracle on each target.

#include "softgrasp/validation/bench_protocol.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <numeric>

#include "softgrasp/core/error.hpp"
#include "softgrasp/planner/candidate_compliance.hpp"
#include "softgrasp/validation/calculix.hpp"
#include "softgrasp/validation/stored_oracle.hpp"

namespace softgrasp::validation {
namespace {

using Clock = std::chrono::steady_clock;

double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

// CPU time of the process (ms): every thread, in case CHOLMOD's BLAS uses
// several; the bench itself runs on one (ccx is a child process).
double process_cpu_ms() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return 1e3 * static_cast<double>(ts.tv_sec) + 1e-6 * static_cast<double>(ts.tv_nsec);
}

std::vector<int> sorted(std::vector<int> v) {
  std::sort(v.begin(), v.end());
  return v;
}

// e_s ratio with a floor so an exactly reached target (e_s = 0) stays finite.
double regret(const OracleEntry& chosen, const OracleEntry& best) {
  constexpr double kFloor = 1e-300;
  return std::max(chosen.terminal_mean_error, kFloor) / std::max(best.terminal_mean_error, kFloor);
}

}  // namespace

const OracleEntry& BenchTrial::entry(const std::vector<int>& set) const {
  for (const OracleEntry& e : oracle) {
    if (e.candidates == set) return e;
  }
  throw core::InputError(fmt::format("bench trial {}: no oracle run for the candidate set asked for", index));
}

double BenchTrial::planner_regret() const { return regret(planner_entry(), oracle_entry()); }
double BenchTrial::distance_regret() const { return regret(distance_entry(), oracle_entry()); }
double BenchTrial::secant_regret() const { return regret(secant_entry(), oracle_entry()); }

std::vector<std::vector<int>> candidate_sets(int n_c, int arms) {
  std::vector<std::vector<int>> sets;
  if (arms == 1) {
    for (int i = 0; i < n_c; ++i) sets.push_back({i});
  } else {
    for (int i = 0; i < n_c; ++i) {
      for (int j = i + 1; j < n_c; ++j) sets.push_back({i, j});
    }
  }
  return sets;
}

std::string BenchRun::label() const {
  return fmt::format("{}_{}arm_{}", scene_name, arms, to_string(source));
}

BenchTrial evaluate_target(const fem::Scene& scene, const planner::FeatureTarget& target,
                           const std::vector<int>& forced, const BenchOptions& options,
                           const StoredOracle* stored, int index) {
  const int n_c = static_cast<int>(scene.candidate_nodes.size());
  if (options.arms != 1 && options.arms != 2) {
    throw core::InputError(
        fmt::format("bench: arms {}: the exhaustive oracle supports 1 or 2", options.arms));
  }
  BenchTrial trial;
  trial.forced = sorted(forced);
  for (const int c : trial.forced)
    trial.forced_tags.push_back(
        scene.mesh
            .node_tags[static_cast<std::size_t>(scene.candidate_nodes.at(static_cast<std::size_t>(c)))]);
  trial.max_feature_displacement = target.max_displacement();

  // Planner: W for every candidate at rest + selection + ranking. The
  // constructor (model, symbolic analysis) is per scene in a real system
  // and is not counted.
  planner::CandidateCompliance compliance(scene, target.constraint_points());
  planner::SelectionOptions selection = options.selection;
  selection.arms = options.arms;
  const auto t_plan = Clock::now();
  const double cpu_plan = process_cpu_ms();
  // W as `so` says (rest, or the secant with its fallback) + selection.
  const auto plan_with = [&](const planner::SelectionOptions& so) {
    const planner::LinearisationReport lin = planner::linearise(scene, compliance, target, so);
    if (lin.status != fem::StepStatus::kOk) {
      throw core::InputError(fmt::format("bench: {}: the compliance at rest failed", target.source));
    }
    planner::GraspPlan p = planner::select_grasps(scene, compliance, target, so);
    planner::record_linearisation(p, lin);
    return p;
  };
  const planner::GraspPlan plan = plan_with(selection);
  trial.planning_ms = ms_since(t_plan);
  trial.planning_cpu_ms = process_cpu_ms() - cpu_plan;
  if (options.judge_secant) {
    planner::SelectionOptions secant = selection;
    secant.linearisation = planner::Linearisation::kSecant;
    const auto t_secant = Clock::now();
    const double cpu_secant = process_cpu_ms();
    const planner::GraspPlan sp = plan_with(secant);
    trial.secant_planning_ms = ms_since(t_secant);
    trial.secant_planning_cpu_ms = process_cpu_ms() - cpu_secant;
    trial.secant_choice = sorted(sp.chosen.candidates);
    trial.secant_fell_back = sp.linearisation != planner::Linearisation::kSecant;
  }
  trial.planner_choice = sorted(plan.chosen.candidates);
  trial.planner_predicted_error = plan.chosen.predicted_error;
  for (const planner::RankedGrasp& r : plan.ranking) trial.planner_ranking.push_back(sorted(r.candidates));

  trial.distance_choice =
      sorted(planner::distance_choice(scene, scene.candidate_nodes, target, scene.mesh.nodes, options.arms));

  // Oracle: the closed loop from every candidate set (or the stored runs).
  const auto t_oracle = Clock::now();
  if (stored != nullptr) {
    trial.oracle = stored_entries(*stored, scene, index, options.arms, target.size(),
                                  trial.forced.empty() ? std::string() : tags_label(trial.forced_tags),
                                  options.loop, options.keep_histories, trial.oracle_ms);
  } else {
    for (std::vector<int>& set : candidate_sets(n_c, options.arms)) {
      std::vector<fem::Index> nodes;
      OracleEntry e;
      for (const int c : set) {
        nodes.push_back(scene.candidate_nodes[static_cast<std::size_t>(c)]);
        e.tags.push_back(scene.mesh.node_tags[static_cast<std::size_t>(nodes.back())]);
      }
      e.candidates = std::move(set);
      const sim::ClosedLoopResult r = sim::simulate_closed_loop(scene, target, nodes, options.loop);
      e.terminal_error = r.terminal_error;
      e.terminal_mean_error = r.terminal_mean_error;
      e.steps = r.steps;
      e.stop = r.stop;
      e.ok = r.stop != sim::LoopStop::kWorldFailed && r.stop != sim::LoopStop::kControllerFailed;
      e.elapsed_ms = r.elapsed_ms;
      if (options.keep_histories) e.history = r.error_history;
      trial.oracle.push_back(std::move(e));
    }
    trial.oracle_ms = ms_since(t_oracle);
  }

  // Oracle ranking by terminal e_s, failed runs last.
  std::vector<std::size_t> order(trial.oracle.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    const OracleEntry& x = trial.oracle[a];
    const OracleEntry& y = trial.oracle[b];
    if (x.ok != y.ok) return x.ok;
    return x.terminal_mean_error < y.terminal_mean_error;
  });
  trial.oracle_best = trial.oracle[order.front()].candidates;
  // The refined planner: the first of the planner's best refine_count
  // entries in the oracle's order (sim::refine_plan's rule: terminal e_f, failed
  // runs last, ties to the better linear rank).
  if (options.refine_count > 0 && !trial.planner_ranking.empty()) {
    const std::size_t m =
        std::min(static_cast<std::size_t>(options.refine_count), trial.planner_ranking.size());
    const OracleEntry* best = nullptr;
    for (std::size_t r = 0; r < m; ++r) {
      const OracleEntry& e = trial.entry(trial.planner_ranking[r]);
      if (best == nullptr || (e.ok && !best->ok) ||
          (e.ok == best->ok && e.terminal_mean_error < best->terminal_mean_error)) {
        best = &e;
      }
    }
    trial.refined_choice = best->candidates;
  }
  for (std::size_t r = 0; r < order.size(); ++r) {
    const std::vector<int>& set = trial.oracle[order[r]].candidates;
    if (set == trial.planner_choice) trial.planner_oracle_rank = static_cast<int>(r);
    if (set == trial.distance_choice) trial.distance_oracle_rank = static_cast<int>(r);
  }
  if (!trial.forced.empty()) {
    for (const int c : trial.forced) {
      const fem::Index node = scene.candidate_nodes[static_cast<std::size_t>(c)];
      for (const planner::FeaturePoint& f : target.features) {
        if (f.node == node)
          trial.forced_displacement = std::max(trial.forced_displacement, f.displacement().norm());
      }
    }
  }
  return trial;
}

BenchTarget make_bench_target(const fem::Scene& scene, const Eigen::MatrixXd& w_cc,
                              const BenchOptions& options, int index) {
  const double diagonal =
      (scene.mesh.nodes.rowwise().maxCoeff() - scene.mesh.nodes.rowwise().minCoeff()).norm();
  const double motion_bound = options.forces.max_feature_motion_fraction * diagonal;
  if (!(options.forces.max_feature_motion_fraction >= 0.0) || options.forces.max_motion_cuts < 0) {
    throw core::InputError(
        "bench: force draw: expected max_feature_motion_fraction >= 0 and max_motion_cuts >= 0");
  }
  const auto t0 = Clock::now();
  BenchTarget out;
  out.load = draw_forced_load(scene, w_cc, options.seed, index, options.arms, options.forces);
  std::optional<planner::FeatureTarget> target;
  while (true) {
    try {
      target = forced_target(scene, out.load, options.source, options, index);
    } catch (const core::InputError&) {  // libfem's Newton did not converge
      if (out.retries >= options.forces.max_retries) throw;
      ++out.retries;
    } catch (const core::SystemError&) {  // ccx did not converge (or failed)
      if (out.retries >= options.forces.max_retries) throw;
      ++out.retries;
    }
    if (target) {
      // Past the bound on the nonlinear response: the same nodes and
      // directions with half the force (the last cut's target is kept).
      if (motion_bound <= 0.0 || target->max_displacement() <= motion_bound ||
          out.motion_cuts >= options.forces.max_motion_cuts) {
        break;
      }
      ++out.motion_cuts;
      target.reset();
    }
    for (Eigen::Vector3d& f : out.load.forces) f *= 0.5;
  }
  out.target = std::move(*target);
  out.elapsed_ms = ms_since(t0);
  return out;
}

BenchRun run_planner_bench(const fem::Scene& scene, const BenchOptions& options,
                           const BenchProgress& progress) {
  if (options.trials < 1)
    throw core::InputError(fmt::format("bench: trials {}: expected >= 1", options.trials));
  if (options.first_trial < 0) throw core::InputError("bench: first trial must be >= 0");
  BenchRun run;
  run.scene_name = scene.name;
  run.scene_path = scene.path;
  run.arms = options.arms;
  run.source = options.source;
  run.seed = options.seed;
  run.num_candidates = static_cast<int>(scene.candidate_nodes.size());
  run.num_features = static_cast<int>(scene.feature_nodes.size());
  run.refine_count = options.refine_count;
  const auto t0 = Clock::now();

  // The candidates' own compliance at rest scales the force draws.
  std::vector<fem::ConstraintPoint> features;
  for (const fem::Index n : scene.feature_nodes) features.push_back(fem::ConstraintPoint::at_node(n));
  planner::CandidateCompliance rest(scene, features);
  if (rest.compute_at_rest() != fem::StepStatus::kOk)
    throw core::InputError("bench: the compliance at rest failed");

  std::optional<StoredOracle> stored;
  if (!options.oracle_from.empty()) stored = load_stored_oracle(options.oracle_from, run.label());

  run.requested_trials = options.trials;
  for (int i = 0; i < options.trials; ++i) {
    if (options.time_budget_s > 0.0 && ms_since(t0) > 1000.0 * options.time_budget_s) break;
    const int index = options.first_trial + i;
    BenchTarget made = make_bench_target(scene, rest.w_cc(), options, index);
    BenchTrial trial = evaluate_target(scene, made.target, made.load.candidates, options,
                                       stored ? &*stored : nullptr, index);
    trial.index = index;
    trial.source = options.source;
    trial.forces = made.load.forces;
    trial.retries = made.retries;
    trial.motion_cuts = made.motion_cuts;
    trial.target_ms = made.elapsed_ms;
    run.trials.push_back(std::move(trial));
    if (progress) progress(i + 1, options.trials, ms_since(t0));
  }
  run.elapsed_ms = ms_since(t0);
  return run;
}

}  // namespace softgrasp::validation
