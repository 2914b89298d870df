#pragma once
// Grasp-point selection (paper §4.3, eqs. 10–11, with the sparsity the
// paper's proof assumes made explicit; docs/planner.md).
//
// With d = δ_f^r − δ_f the desired feature motion (m, 3 n_f) and W_fc the
// compliance of every candidate (candidate_compliance.hpp), the predicted
// feature error of grasping the subset S (|S| = k) with forces Δλ_S is
//
//   e_f(S) = min_{Δλ_S} ‖W_fS Δλ_S − d‖²   [ + ridge ‖Δλ_S‖² ]   (m²)
//            subject to |Δλ_S,i| ≤ force_bound (optional, N)
//
// (the free candidates carry no force: W_fS is a column sub-block). Methods:
//   exact    : every C(n_c, k) subset (libqp GroupSelector::exact). Exact
//              e_f for every subset.
//   sparse   : greedy forward selection + best-improvement swaps (libqp
//              SelectionMethod::kSparse), the fallback when C(n_c, k) is large.
//   paper    : the paper's rule: QP (11) over all candidates at once, rank
//              by ‖Δλ_c‖, take the top k (libqp SelectionMethod::kPaper).
//   distance : the baseline of §5.2: grasp where the initial-to-target
//              displacement is largest (see DistanceDisplacement below).
//   automatic: exact if C(n_c, k) ≤ max_enumeration, else sparse.
//
// Ranking (GraspPlan::ranking, best first): for k = 1 every candidate, for
// k = 2 every pair, for k ≥ 3 every candidate (entry = the best subset found
// that contains it, as libqp ranks). Each entry's predicted_error is the
// exact e_f of that subset (refitted, bounds included). The order:
//   exact, sparse: by predicted_error (for sparse, the method's choice first);
//   paper        : by score = Σ_{c∈S} ‖Δλ_c‖ of the all-candidate fit (N), descending;
//   distance     : by score = Σ_{c∈S} displacement of c (m), descending, the
//                  method's choice first.
//
// Setup (plan_grasps, GraspSelection's constructor) throws core::InputError for
// bad input; nothing here runs on the real-time path.

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "softgrasp/core/error.hpp"
#include "softgrasp/fem/mesh.hpp"
#include "softgrasp/fem/scene.hpp"
#include "softgrasp/planner/candidate_compliance.hpp"
#include "softgrasp/planner/choices.hpp"
#include "softgrasp/planner/target_configuration.hpp"
#include "softgrasp/planner/targets.hpp"

namespace softgrasp::planner {

struct SelectionOptions {
  /// k: grasp points to choose (arms), 1 ≤ k ≤ n_c.
  int arms = 1;
  GraspMethod method = GraspMethod::kAutomatic;
  /// Per-candidate force bound (N): |Δλ_c,i| ≤ force_bound for each of the
  /// 3 components (the box around the ball ‖Δλ_c‖ ≤ force_bound; a norm
  /// bound is not a QP). 0: unbounded.
  double force_bound = 0.0;
  /// Weight of ‖Δλ‖² in the fit (m²/N²), ≥ 0. 0: plain least squares.
  double ridge = 0.0;
  /// automatic: exact if C(n_c, k) ≤ this, else sparse; exact refuses
  /// larger problems (core::InputError suggesting sparse).
  std::uint64_t max_enumeration = 2'000'000;
  /// Used by plan_grasps / linearise (select_grasps takes W as computed).
  Linearisation linearisation = Linearisation::kRest;
  TargetConfigurationOptions target_configuration{};
};

/// One grasp (a candidate subset) with its predicted error.
struct RankedGrasp {
  /// Indices into the candidate list (Scene::candidate_nodes), ascending.
  std::vector<int> candidates;
  /// Internal node indices and mesh node tags (user-facing ids), same order.
  std::vector<fem::Index> nodes;
  std::vector<fem::Tag> tags;
  /// Predicted e_f = ‖W_fS Δλ_S − d‖² (m²) after the best fit on S.
  double predicted_error = 0.0;
  /// The method's sort key (see the header comment; m², N or m).
  double score = 0.0;
};

struct SelectionTiming {
  /// Model, workspace and CHOLMOD symbolic analysis (once per scene, ms).
  double setup_ms = 0.0;
  /// Assemble K, refactorise, 3 n_c solves → W_fc (per plan, ms).
  double compliance_ms = 0.0;
  /// The method's selection (ms).
  double selection_ms = 0.0;
  /// Evaluating and sorting the ranking (ms).
  double ranking_ms = 0.0;
  /// The target-configuration estimate of the secant linearisation (ms;
  /// 0 at rest). compliance_ms then covers both factorisations.
  double target_configuration_ms = 0.0;
  /// target configuration + compliance + selection + ranking: the planning
  /// time (ms).
  double planning_ms = 0.0;
};

struct GraspPlan {
  /// The method actually run (automatic resolved).
  GraspMethod method = GraspMethod::kExact;
  int arms = 1;
  int num_candidates = 0;
  int num_features = 0;
  RankedGrasp chosen;
  /// Δλ fitted on the chosen grasp (N), 3 k, chosen.nodes order.
  Eigen::VectorXd delta_lambda;
  /// δ_f + W_fS Δλ_S (m, 3 n_f): the predicted feature positions.
  Eigen::VectorXd predicted_features;
  /// ‖d‖² (m²): e_f with no grasp at all.
  double initial_error = 0.0;
  /// chosen.predicted_error / n_f (m², eq. 15).
  double predicted_mean_error = 0.0;
  std::vector<RankedGrasp> ranking;
  std::uint64_t subsets_evaluated = 0;
  SelectionTiming timing;
  /// Where W_fc was linearised (rest if the secant's estimate failed).
  Linearisation linearisation = Linearisation::kRest;
  /// Warnings (e.g. n_f < n_c for the paper rule: Proposition 1 does not hold).
  std::vector<std::string> notes;
};

/// How the distance baseline measures a candidate's displacement.
enum class DistanceDisplacement {
  /// The target's registered nodal displacement at the candidate node (IOS
  /// targets, which carry registered positions).
  kRegisteredNode,
  /// The displacement of the feature point nearest to the candidate (IOK).
  kNearestFeature,
};

/// Selection on a CandidateCompliance already computed at the target's
/// current configuration: W_fc from `compliance`, d from `target`. Throws
/// core::InputError for k outside [1, n_c], a target with fewer than k features
/// or a feature count that does not match, a bad bound, exact beyond
/// max_enumeration, or a failed selection.
[[nodiscard]] GraspPlan select_grasps(const fem::Scene& scene, const CandidateCompliance& compliance,
                                      const FeatureTarget& target, const SelectionOptions& options = {});

/// How `compliance` was computed by linearise().
struct LinearisationReport {
  fem::StepStatus status = fem::StepStatus::kOk;
  /// What was used: kSecant only if the estimate converged.
  Linearisation used = Linearisation::kRest;
  TargetConfiguration configuration;
  /// Why the secant fell back to rest (empty otherwise).
  std::string note;
};

/// Computes `compliance` as options.linearisation says: at rest, or the
/// secant to estimate_target_configuration(target). If the estimate does
/// not converge (or its factorisation fails) the compliance is computed at
/// rest and the report says why.
[[nodiscard]] LinearisationReport linearise(const fem::Scene& scene, CandidateCompliance& compliance,
                                            const FeatureTarget& target, const SelectionOptions& options);

/// select_grasps on a compliance from linearise(): adds the estimate's time,
/// the linearisation used and its note to the plan.
void record_linearisation(GraspPlan& plan, const LinearisationReport& report);

/// The whole plan: CandidateCompliance for the scene's candidates and the
/// target's features, W at the rest configuration or the secant
/// (options.linearisation; the target's current positions must be the rest
/// ones, as load_target gives), then select_grasps. Timing includes the setup.
[[nodiscard]] GraspPlan plan_grasps(const fem::Scene& scene, const FeatureTarget& target,
                                    const SelectionOptions& options = {});

/// The displacement the distance baseline assigns to each candidate (m),
/// candidate order; `positions` are the configuration the target was made
/// at (3 × num_nodes).
[[nodiscard]] std::vector<double> candidate_displacements(const fem::Scene& scene,
                                                          std::span<const fem::Index> candidates,
                                                          const FeatureTarget& target,
                                                          const Eigen::Matrix3Xd& positions,
                                                          DistanceDisplacement* used = nullptr);

/// The distance baseline's choice of k candidates (indices into
/// `candidates`, ascending). k = 1: the candidate with the largest
/// displacement. k ≥ 2 (the paper's two-key-point variant): walk the feature
/// points by decreasing ‖δ_f^r − δ_f‖ and take each one's nearest candidate
/// not yet taken, until k.
[[nodiscard]] std::vector<int> distance_choice(const fem::Scene& scene,
                                               std::span<const fem::Index> candidates,
                                               const FeatureTarget& target, const Eigen::Matrix3Xd& positions,
                                               int k);

}  // namespace softgrasp::planner
