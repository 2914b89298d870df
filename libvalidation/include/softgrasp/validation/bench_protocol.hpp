#pragma once
// The paper's §5.2 validation protocol as a reproducible benchmark
// (docs/bench/planner.md): for a scene, N random targets made by forward
// nonlinear (Neo-Hookean) FEM under random forces on 1 (single-arm) or 2
// (dual-arm) random candidate nodes — by libfem or by CalculiX — and for each
// target
//   - the planner's choice and ranking (SelectionOptions, default: auto),
//   - the distance baseline's choice (distance_choice),
//   - the exhaustive oracle: sim::simulate_closed_loop from every candidate
//     (k = 1) or every pair (k = 2), ranked by terminal e_s.
// Metrics (BenchSummary): top-1 agreement with the oracle and with the
// forced node(s), regret = e_s(chosen) / e_s(oracle best), the mean feature
// error reduction over the distance baseline, planning and oracle times.
//
// Reproducible: trial i's draws come from std::mt19937_64 seeded with
// (seed, i) through std::seed_seq, so they do not depend on the source, on
// the number of trials or on which other trials ran; --source both gives the
// libfem and CalculiX targets the same forces.
//
// Offline tooling (not the real-time path): allocates, throws core::InputError
// for bad options and core::SystemError when ccx fails.

#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <iosfwd>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "softgrasp/core/error.hpp"
#include "softgrasp/fem/scene.hpp"
#include "softgrasp/fem/static_solver.hpp"
#include "softgrasp/planner/grasp_selection.hpp"
#include "softgrasp/planner/targets.hpp"
#include "softgrasp/sim/closed_loop.hpp"

namespace softgrasp::validation {

/// Which forward FEM code makes the targets (kFile: a user's target file,
/// evaluated by evaluate_target; no forced node).
enum class TargetSource { kLibfem, kCalculix, kFile };

/// "libfem", "calculix", "file".
[[nodiscard]] std::string_view to_string(TargetSource source);
[[nodiscard]] std::optional<TargetSource> parse_target_source(std::string_view name);

/// How the random forces are drawn (per forced candidate c): a direction
/// uniform on the unit sphere, then a magnitude that makes the *linear*
/// displacement of c along its own force, ‖W_cc,c n‖ |f|, a uniform draw in
/// [min, max] × the mesh's bounding-box diagonal. Scaling by the node's own
/// compliance keeps the deformation visible at stiff nodes and the Newton
/// solve converging at compliant ones (a point load on a thin sheet needs
/// ~100× less force than one near the liver's support).
struct ForceDraw {
  /// Fraction of the bounding-box diagonal (0.27 m liver, 0.18 m tissue).
  double min_displacement_fraction = 0.03;
  double max_displacement_fraction = 0.08;
  /// If the forward solve fails, the magnitudes are halved and the solve
  /// retried, at most this many times (the trial records the retries).
  int max_retries = 3;
  /// Load increments of libfem's Newton solve.
  int load_steps = 6;
  /// Bound on the target's *nonlinear* response: if a feature moves more
  /// than this fraction of the bounding-box diagonal, the magnitudes are
  /// halved and the target made again (at most max_motion_cuts times; the
  /// trial records the cuts). The linear draw above cannot bound it: on the
  /// thin tissue sheet a drawn 14 mm moved features by up to 15 cm (the free
  /// corner flips), far outside what a surgeon's retraction does (§5.2) and
  /// outside any linearisation. Default 2 × max_displacement_fraction; 0:
  /// no bound (the session-2 protocol).
  double max_feature_motion_fraction = 0.16;
  int max_motion_cuts = 4;
};

struct BenchOptions {
  /// Number of targets (≥ 1).
  int trials = 10;
  /// First trial index (trial i uses seed (seed, i)); lets a run be split.
  int first_trial = 0;
  std::uint64_t seed = 1;
  /// 1 (single-arm) or 2 (dual-arm).
  int arms = 1;
  TargetSource source = TargetSource::kLibfem;
  ForceDraw forces{};
  /// The planner (default method: auto → exact).
  planner::SelectionOptions selection{};
  /// The oracle's closed loop (default: Neo-Hookean world, same E).
  sim::ClosedLoopOptions loop{};
  /// Working directory for CalculiX jobs (one per trial; created).
  std::filesystem::path calculix_dir = "out/bench/planner/ccx";
  /// Keep every candidate's e_f history (for the plots).
  bool keep_histories = true;
  /// The refined planner the benchmark also judges: the best of the
  /// planner's first `refine_count` ranking entries by the oracle's own
  /// closed loop — what `plan --refine M` with the same loop options picks
  /// (sim::refine_plan), read off the oracle runs at no extra cost. 0: not reported.
  int refine_count = 5;
  /// Also judge the planner with the secant linearisation (the plain
  /// planner uses selection.linearisation, rest by default): same method,
  /// W = ½ (W(rest) + W(x*)) with x* estimated from the target
  /// (target_configuration.hpp). Costs a nonlinear solve per target, no
  /// oracle run.
  bool judge_secant = true;
  /// A directory of an earlier run (same scene, arms, source, seed and
  /// loop options) whose oracle is read back instead of run
  /// (stored_oracle.hpp). Empty: run the oracle.
  std::filesystem::path oracle_from;
  /// Wall-time budget of the run (s): no new target is started once it is
  /// spent, so the run may end with fewer than `trials` targets (the run
  /// and its summary say how many). 0: none.
  double time_budget_s = 0.0;
};

/// One oracle run: the closed loop from one candidate (or pair).
struct OracleEntry {
  /// Indices into Scene::candidate_nodes, ascending.
  std::vector<int> candidates;
  std::vector<fem::Tag> tags;
  double terminal_error = 0.0;       // e_f (m²)
  double terminal_mean_error = 0.0;  // e_s = e_f / n_f (m²)
  int steps = 0;
  sim::LoopStop stop = sim::LoopStop::kMaxSteps;
  /// False for a failed world solve or controller step (ranked last).
  bool ok = true;
  std::vector<double> history;  // e_f per observation (m²)
  double elapsed_ms = 0.0;
};

/// The outcome of one target.
struct BenchTrial {
  int index = 0;
  TargetSource source = TargetSource::kLibfem;
  /// Forced candidates (indices into candidate_nodes, ascending), their tags
  /// and forces (N), same order.
  std::vector<int> forced;
  std::vector<fem::Tag> forced_tags;
  std::vector<Eigen::Vector3d> forces;
  /// Force halvings needed for the forward solve to converge.
  int retries = 0;
  /// Force halvings made because a feature moved more than the draw's bound.
  int motion_cuts = 0;
  /// Largest feature displacement of the target (m), and at the forced node(s).
  double max_feature_displacement = 0.0;
  double forced_displacement = 0.0;
  double target_ms = 0.0;
  /// Chosen sets (candidate indices, ascending).
  std::vector<int> planner_choice;
  std::vector<int> distance_choice;
  std::vector<int> oracle_best;
  /// The refined planner's choice (BenchOptions::refine_count; empty if 0).
  std::vector<int> refined_choice;
  /// The secant planner (BenchOptions::judge_secant; empty if off): its
  /// choice, planning wall and CPU time (estimate included), and whether
  /// its estimate failed so that it fell back to rest.
  std::vector<int> secant_choice;
  double secant_planning_ms = 0.0;
  double secant_planning_cpu_ms = 0.0;
  bool secant_fell_back = false;
  /// The planner's ranking (best first), as candidate sets.
  std::vector<std::vector<int>> planner_ranking;
  double planner_predicted_error = 0.0;
  /// W for every candidate + selection + ranking (ms), and the oracle (ms).
  double planning_ms = 0.0;
  double oracle_ms = 0.0;
  /// The planning's CPU time (ms, the process's: all its threads): the
  /// one-core figure, which wall time overstates on a loaded machine.
  double planning_cpu_ms = 0.0;
  /// Every candidate (k = 1) or pair (k = 2), in enumeration order.
  std::vector<OracleEntry> oracle;
  /// Position of the planner's / distance's choice in the oracle's ranking
  /// by terminal e_s (0 = best).
  int planner_oracle_rank = 0;
  int distance_oracle_rank = 0;

  [[nodiscard]] const OracleEntry& entry(const std::vector<int>& set) const;
  [[nodiscard]] const OracleEntry& planner_entry() const { return entry(planner_choice); }
  [[nodiscard]] const OracleEntry& distance_entry() const { return entry(distance_choice); }
  [[nodiscard]] const OracleEntry& oracle_entry() const { return entry(oracle_best); }
  [[nodiscard]] const OracleEntry& refined_entry() const { return entry(refined_choice); }
  [[nodiscard]] const OracleEntry& secant_entry() const { return entry(secant_choice); }
  /// e_s(chosen) / e_s(oracle best) (≥ 1).
  [[nodiscard]] double planner_regret() const;
  [[nodiscard]] double distance_regret() const;
  [[nodiscard]] double secant_regret() const;
};

struct BenchRun {
  std::string scene_name;
  std::filesystem::path scene_path;
  int arms = 1;
  TargetSource source = TargetSource::kLibfem;
  std::uint64_t seed = 1;
  int num_candidates = 0;
  int num_features = 0;
  /// BenchOptions::refine_count of the run.
  int refine_count = 0;
  std::vector<BenchTrial> trials;
  /// Targets asked for (trials.size() is fewer if the time budget ran out).
  int requested_trials = 0;
  double elapsed_ms = 0.0;
  /// "liver_1arm_libfem": the file stem of this run's outputs.
  [[nodiscard]] std::string label() const;
};

struct BenchSummary {
  std::string label;
  int trials = 0;
  int requested_trials = 0;
  int arms = 1;
  TargetSource source = TargetSource::kLibfem;
  /// Shares in [0, 1].
  double planner_oracle_agreement = 0.0;
  double planner_forced_agreement = 0.0;
  double distance_oracle_agreement = 0.0;
  double distance_forced_agreement = 0.0;
  double oracle_forced_agreement = 0.0;
  /// Share of targets with regret ≤ 1.05 (near-ties count as agreement).
  double planner_regret_within_5pct = 0.0;
  double distance_regret_within_5pct = 0.0;
  double planner_regret_median = 1.0, planner_regret_p95 = 1.0;
  /// The refined planner (refine_count > 0): agreement, mean e_f, reduction.
  int refine_count = 0;
  double refined_oracle_agreement = 0.0;
  double refined_mean_error = 0.0;
  double refined_reduction_over_distance = 0.0;
  double distance_regret_median = 1.0, distance_regret_p95 = 1.0;
  /// The secant planner (every target judged it): agreement with the
  /// oracle and the forced node(s), regret, mean e_f, reduction, planning
  /// time, fallbacks to rest.
  bool secant = false;
  double secant_oracle_agreement = 0.0;
  double secant_forced_agreement = 0.0;
  double secant_regret_within_5pct = 0.0;
  double secant_regret_median = 1.0, secant_regret_p95 = 1.0;
  double secant_mean_error = 0.0;
  double secant_reduction_over_distance = 0.0;
  double secant_planning_ms_median = 0.0, secant_planning_ms_p99 = 0.0;
  double secant_planning_cpu_ms_median = 0.0, secant_planning_cpu_ms_p99 = 0.0;
  int secant_fallbacks = 0;
  /// Mean terminal e_f over the targets (m²).
  double planner_mean_error = 0.0;
  double distance_mean_error = 0.0;
  double oracle_mean_error = 0.0;
  /// 1 − mean e_f(planner) / mean e_f(distance) (paper: 0.54 tissue, 0.93 liver).
  double reduction_over_distance = 0.0;
  double oracle_reduction_over_distance = 0.0;
  double planning_ms_median = 0.0, planning_ms_p99 = 0.0;
  double planning_cpu_ms_median = 0.0, planning_cpu_ms_p99 = 0.0;
  double oracle_ms_median = 0.0;
  double target_ms_median = 0.0;
  int failed_runs = 0;
  int force_retries = 0;
  int motion_cuts = 0;
};

/// Called after each target with (done, total, elapsed ms).
using BenchProgress = std::function<void(int, int, double)>;

/// Every candidate set the exhaustive oracle runs, in its order: {i} for
/// arms = 1, {i, j} with i < j for arms = 2 (indices into candidate_nodes).
[[nodiscard]] std::vector<std::vector<int>> candidate_sets(int n_c, int arms);

/// Random forces for trial `index` (forced candidates and force vectors),
/// drawn as ForceDraw says; `w_cc` is the candidates' compliance at rest
/// (CandidateCompliance::w_cc()).
struct ForcedLoad {
  std::vector<int> candidates;
  std::vector<Eigen::Vector3d> forces;
};
[[nodiscard]] ForcedLoad draw_forced_load(const fem::Scene& scene, const Eigen::MatrixXd& w_cc,
                                          std::uint64_t seed, int index, int arms, const ForceDraw& draw);

/// The target of a forced load by `source` (Neo-Hookean, the scene's E and
/// ν, NLGEOM for ccx), with the scene's feature nodes as features (current =
/// rest). Throws core::InputError if the forward solve does not converge and
/// core::SystemError if ccx fails.
[[nodiscard]] planner::FeatureTarget forced_target(const fem::Scene& scene, const ForcedLoad& load,
                                                   TargetSource source, const BenchOptions& options,
                                                   int index);

/// Trial `index`'s target as run_planner_bench makes it: the force draw,
/// the forward solve (forces halved on failure: retries) and the bound on
/// the response (forces halved past it: motion cuts). `w_cc` as for
/// draw_forced_load. Throws what forced_target throws after the last retry.
struct BenchTarget {
  ForcedLoad load;
  planner::FeatureTarget target;
  int retries = 0;
  int motion_cuts = 0;
  double elapsed_ms = 0.0;
};
[[nodiscard]] BenchTarget make_bench_target(const fem::Scene& scene, const Eigen::MatrixXd& w_cc,
                                            const BenchOptions& options, int index);

struct StoredOracle;

/// Planner, distance and exhaustive oracle on one target (k = target arms).
/// `forced` may be empty (a user's target: agreement with it is then false).
/// With `stored`, the oracle of trial `index` is read from it, not run.
[[nodiscard]] BenchTrial evaluate_target(const fem::Scene& scene, const planner::FeatureTarget& target,
                                         const std::vector<int>& forced, const BenchOptions& options,
                                         const StoredOracle* stored = nullptr, int index = 0);

/// The whole protocol for one scene, arms and source.
[[nodiscard]] BenchRun run_planner_bench(const fem::Scene& scene, const BenchOptions& options,
                                         const BenchProgress& progress = {});

[[nodiscard]] BenchSummary summarize(const BenchRun& run);

/// One row per target. Header (kBenchCsvHeader, documented in docs/bench/planner.md).
extern const char* const kBenchCsvHeader;
void write_bench_csv(std::ostream& out, const BenchRun& run);
/// One row per (target, candidate set, step): trial,nodes,step,error,
/// planner,distance,oracle,forced (the last four 0/1).
extern const char* const kHistoryCsvHeader;
void write_history_csv(std::ostream& out, const BenchRun& run);
/// JSON object of a summary (one line), and a JSON array of several; a
/// figure without data is 0. A human table of several.
[[nodiscard]] std::string summary_json(const BenchSummary& s);
[[nodiscard]] std::string summaries_json(const std::vector<BenchSummary>& summaries);
[[nodiscard]] std::string summary_table(const std::vector<BenchSummary>& summaries);

/// Candidate sets joined by '+' (tags), e.g. "284" or "12+284".
[[nodiscard]] std::string tags_label(const std::vector<fem::Tag>& tags);

}  // namespace softgrasp::validation
