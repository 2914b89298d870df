#include "softgrasp/planner/grasp_selection.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numeric>

#include "softgrasp/core/error.hpp"
#include "softgrasp/planner/method_choice.hpp"
#include "softgrasp/qp/group_selection.hpp"

namespace softgrasp::planner {
namespace {

using Clock = std::chrono::steady_clock;

double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

std::string scene_name(const fem::Scene& scene) {
  return scene.path.empty() ? scene.name : scene.path.string();
}

/// ‖W_S x − d‖² for the subset `groups` with forces x (3 per group).
double residual_squared(const Eigen::MatrixXd& w, const Eigen::VectorXd& d, std::span<const int> groups,
                        const double* x, Eigen::VectorXd& scratch) {
  scratch = -d;
  for (std::size_t l = 0; l < groups.size(); ++l) {
    const Eigen::Map<const Eigen::Vector3d> xg(x + 3 * l);
    scratch.noalias() += w.middleCols<3>(3 * static_cast<Eigen::Index>(groups[l])) * xg;
  }
  return scratch.squaredNorm();
}

RankedGrasp make_entry(const fem::Scene& scene, std::span<const fem::Index> candidates,
                       std::vector<int> groups, double predicted_error, double score) {
  std::sort(groups.begin(), groups.end());
  RankedGrasp r;
  r.candidates = std::move(groups);
  for (const int g : r.candidates) {
    const fem::Index node = candidates[static_cast<std::size_t>(g)];
    r.nodes.push_back(node);
    r.tags.push_back(scene.mesh.node_tags[static_cast<std::size_t>(node)]);
  }
  r.predicted_error = predicted_error;
  r.score = score;
  return r;
}

/// The one place a planner method becomes libqp's. The distance baseline
/// ranks by displacement, but its predicted errors are exact refits.
qp::SelectionMethod libqp_method(GraspMethod m) {
  switch (m) {
    case GraspMethod::kAutomatic:
      return qp::SelectionMethod::kAutomatic;
    case GraspMethod::kSparse:
      return qp::SelectionMethod::kSparse;
    case GraspMethod::kPaper:
      return qp::SelectionMethod::kPaper;
    case GraspMethod::kExact:
    case GraspMethod::kDistance:
      return qp::SelectionMethod::kExact;
  }
  return qp::SelectionMethod::kExact;
}

bool lexicographic_less(const RankedGrasp& a, const RankedGrasp& b) { return a.candidates < b.candidates; }

}  // namespace

std::vector<double> candidate_displacements(const fem::Scene& scene, std::span<const fem::Index> candidates,
                                            const FeatureTarget& target, const Eigen::Matrix3Xd& positions,
                                            DistanceDisplacement* used) {
  std::vector<double> out(candidates.size(), 0.0);
  const bool registered = target.registered_positions.cols() == scene.mesh.num_nodes() &&
                          target.registered_positions.cols() == positions.cols();
  if (used != nullptr)
    *used = registered ? DistanceDisplacement::kRegisteredNode : DistanceDisplacement::kNearestFeature;
  for (std::size_t c = 0; c < candidates.size(); ++c) {
    const fem::Index node = candidates[c];
    if (registered) {
      out[c] = (target.registered_positions.col(node) - positions.col(node)).norm();
      continue;
    }
    const Eigen::Vector3d p = positions.col(node);
    double best = std::numeric_limits<double>::infinity();
    for (const FeaturePoint& f : target.features) {
      const double dist = (f.current - p).squaredNorm();
      if (dist < best) {
        best = dist;
        out[c] = f.displacement().norm();
      }
    }
  }
  return out;
}

std::vector<int> distance_choice(const fem::Scene& scene, std::span<const fem::Index> candidates,
                                 const FeatureTarget& target, const Eigen::Matrix3Xd& positions, int k) {
  const int n = static_cast<int>(candidates.size());
  const std::vector<double> disp = candidate_displacements(scene, candidates, target, positions);
  std::vector<int> chosen;
  if (k == 1) {
    int best = 0;
    for (int c = 1; c < n; ++c) {
      if (disp[static_cast<std::size_t>(c)] > disp[static_cast<std::size_t>(best)]) best = c;
    }
    chosen.push_back(best);
    return chosen;
  }
  // The paper's two-key-point variant: the candidates nearest the feature
  // points with the largest displacements, distinct.
  std::vector<int> order(target.features.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
    return target.features[static_cast<std::size_t>(a)].displacement().norm() >
           target.features[static_cast<std::size_t>(b)].displacement().norm();
  });
  for (const int f : order) {
    if (static_cast<int>(chosen.size()) == k) break;
    const Eigen::Vector3d p = target.features[static_cast<std::size_t>(f)].current;
    int nearest = 0;
    double best = std::numeric_limits<double>::infinity();
    for (int c = 0; c < n; ++c) {
      const double dist = (positions.col(candidates[static_cast<std::size_t>(c)]) - p).squaredNorm();
      if (dist < best) {
        best = dist;
        nearest = c;
      }
    }
    if (std::find(chosen.begin(), chosen.end(), nearest) == chosen.end()) chosen.push_back(nearest);
  }
  // Fewer distinct nearest candidates than k: fill by candidate displacement.
  std::vector<int> by_disp(static_cast<std::size_t>(n));
  std::iota(by_disp.begin(), by_disp.end(), 0);
  std::stable_sort(by_disp.begin(), by_disp.end(), [&](int a, int b) {
    return disp[static_cast<std::size_t>(a)] > disp[static_cast<std::size_t>(b)];
  });
  for (const int c : by_disp) {
    if (static_cast<int>(chosen.size()) == k) break;
    if (std::find(chosen.begin(), chosen.end(), c) == chosen.end()) chosen.push_back(c);
  }
  std::sort(chosen.begin(), chosen.end());
  return chosen;
}

GraspPlan select_grasps(const fem::Scene& scene, const CandidateCompliance& compliance,
                        const FeatureTarget& target, const SelectionOptions& options) {
  const std::string name = scene_name(scene);
  const int n = compliance.num_candidates();
  const int k = options.arms;
  if (k < 1 || k > n) {
    throw core::InputError(
        fmt::format("{}: arms: expected 1 <= K <= {} (the number of candidates), got {}", name, n, k));
  }
  if (target.size() != compliance.num_features()) {
    throw core::InputError(
        fmt::format("{}: the target has {} feature points but the compliance was built for {}", target.source,
                    target.size(), compliance.num_features()));
  }
  require_feature_count(target, k, fmt::format("selecting {} grasp point(s)", k));
  if (!std::isfinite(options.force_bound) || options.force_bound < 0.0) {
    throw core::InputError(fmt::format("force_bound: expected a finite force >= 0 N (0: unbounded), got {}",
                                       options.force_bound));
  }
  if (!std::isfinite(options.ridge) || options.ridge < 0.0) {
    throw core::InputError(fmt::format("ridge: expected a finite weight >= 0, got {}", options.ridge));
  }

  const GraspMethod method = resolve_grasp_method(options.method, n, k, options.max_enumeration);

  GraspPlan plan;
  plan.method = method;
  plan.arms = k;
  plan.num_candidates = n;
  plan.num_features = target.size();

  const Eigen::MatrixXd& w = compliance.w_fc();
  const Eigen::VectorXd d = target.displacement_stacked();
  const Eigen::VectorXd current = target.current_stacked();
  plan.initial_error = d.squaredNorm();
  const std::span<const fem::Index> candidates(compliance.candidates());

  qp::SelectionSettings settings;
  settings.method = libqp_method(method);
  settings.ridge = options.ridge;
  settings.bounded = options.force_bound > 0.0;
  settings.max_enumeration = options.max_enumeration;
  const qp::SelectionDimensions dims{w.rows(), n, k};
  qp::GroupSelector selector(dims, settings);
  if (!selector.update_w(w)) throw core::InputError(fmt::format("{}: W_fc has non-finite entries", name));
  if (!selector.update_e(d)) {
    throw core::InputError(fmt::format("{}: the target displacement has non-finite entries", target.source));
  }
  if (settings.bounded) {
    const Eigen::VectorXd upper = Eigen::VectorXd::Constant(3 * n, options.force_bound);
    (void)selector.update_bounds(-upper, upper);
  }

  // Selection (for distance, the exact selector only serves the ranking's
  // predicted errors and is timed as ranking).
  const auto t_sel = Clock::now();
  const qp::SelectionResult result = selector.select();
  if (!qp::is_solved(result.status)) {
    throw core::InputError(fmt::format("{}: selection ({}) failed: {} ({})", name, to_string(method),
                                       qp::to_string(result.status), result.message));
  }
  const double libqp_ms = ms_since(t_sel);
  std::vector<int> chosen(result.groups.begin(), result.groups.end());
  std::vector<double> disp;
  double distance_ms = 0.0;
  if (method == GraspMethod::kDistance) {
    const auto t_dist = Clock::now();
    disp = candidate_displacements(scene, candidates, target, compliance.positions());
    chosen = distance_choice(scene, candidates, target, compliance.positions(), k);
    distance_ms = ms_since(t_dist);
  }
  plan.subsets_evaluated = method == GraspMethod::kDistance ? 0 : result.subsets_evaluated;
  plan.timing.selection_ms = method == GraspMethod::kDistance ? distance_ms : libqp_ms;
  // Per-candidate scores of the paper rule (‖Δλ_c‖ of the all-candidate fit).
  std::vector<double> paper_score(static_cast<std::size_t>(n), 0.0);
  std::vector<double> libqp_objective(static_cast<std::size_t>(n), 0.0);
  for (const qp::RankEntry& e : result.ranking) {
    paper_score[static_cast<std::size_t>(e.group)] = e.score;
    libqp_objective[static_cast<std::size_t>(e.group)] = e.objective;
  }

  // Ranking.
  const auto t_rank = Clock::now();
  Eigen::VectorXd scratch(w.rows());
  std::vector<double> x(static_cast<std::size_t>(3 * k), 0.0);
  const auto evaluate = [&](std::span<const int> groups) {
    (void)selector.evaluate_subset(groups, x.data());
    return residual_squared(w, d, groups, x.data(), scratch);
  };
  const auto score_of = [&](std::span<const int> groups, double pe) {
    double s = 0.0;
    switch (method) {
      case GraspMethod::kPaper:
        for (const int g : groups) s += paper_score[static_cast<std::size_t>(g)];
        return s;
      case GraspMethod::kDistance:
        for (const int g : groups) s += disp[static_cast<std::size_t>(g)];
        return s;
      default:
        return pe;
    }
  };
  if (k <= 2) {
    if (k == 1) {
      for (int a = 0; a < n; ++a) {
        const int g[1] = {a};
        const double pe = evaluate(g);
        plan.ranking.push_back(make_entry(scene, candidates, {a}, pe, score_of(g, pe)));
      }
    } else {
      plan.ranking.reserve(static_cast<std::size_t>(n * (n - 1) / 2));
      for (int a = 0; a < n; ++a) {
        for (int b = a + 1; b < n; ++b) {
          const int g[2] = {a, b};
          const double pe = evaluate(g);
          plan.ranking.push_back(make_entry(scene, candidates, {a, b}, pe, score_of(g, pe)));
        }
      }
    }
  } else {
    // k ≥ 3: one entry per candidate, the best subset found containing it.
    for (int a = 0; a < n; ++a) {
      const double pe = libqp_objective[static_cast<std::size_t>(a)];
      const int g[1] = {a};
      plan.ranking.push_back(make_entry(scene, candidates, {a}, pe, score_of(g, pe)));
    }
  }
  const bool descending = method == GraspMethod::kPaper || method == GraspMethod::kDistance;
  std::stable_sort(plan.ranking.begin(), plan.ranking.end(), [&](const RankedGrasp& a, const RankedGrasp& b) {
    if (descending) {
      if (a.score != b.score) return a.score > b.score;
    } else if (a.predicted_error != b.predicted_error) {
      return a.predicted_error < b.predicted_error;
    }
    return lexicographic_less(a, b);
  });
  // The method's choice goes first (sparse and distance need not agree with their sort key).
  if (k <= 2) {
    const auto it = std::find_if(plan.ranking.begin(), plan.ranking.end(),
                                 [&](const RankedGrasp& r) { return r.candidates == chosen; });
    if (it != plan.ranking.end()) std::rotate(plan.ranking.begin(), it, it + 1);
  }

  // The chosen grasp, refitted.
  std::sort(chosen.begin(), chosen.end());
  const double pe = evaluate(chosen);
  plan.chosen = make_entry(scene, candidates, chosen, pe, score_of(chosen, pe));
  plan.delta_lambda = Eigen::Map<const Eigen::VectorXd>(x.data(), 3 * k);
  plan.predicted_features = current + d + scratch;  // δ_f + W_S Δλ = δ_f + d + (W_S Δλ − d)
  plan.predicted_mean_error = pe / static_cast<double>(target.size());
  plan.timing.ranking_ms = ms_since(t_rank) + (method == GraspMethod::kDistance ? libqp_ms : 0.0);
  plan.timing.compliance_ms = compliance.compute_ms();
  plan.timing.setup_ms = compliance.setup_ms();
  plan.timing.planning_ms = plan.timing.compliance_ms + plan.timing.selection_ms + plan.timing.ranking_ms;

  if (method == GraspMethod::kPaper && target.size() < n) {
    plan.notes.push_back(
        fmt::format("paper rule with n_f = {} < n_c = {}: Proposition 1 does not hold, the all-candidate fit "
                    "is not unique "
                    "(minimum-norm solution used)",
                    target.size(), n));
  }
  return plan;
}

LinearisationReport linearise(const fem::Scene& scene, CandidateCompliance& compliance,
                              const FeatureTarget& target, const SelectionOptions& options) {
  LinearisationReport report;
  if (options.linearisation == Linearisation::kSecant) {
    report.configuration = estimate_target_configuration(scene, target, options.target_configuration);
    if (report.configuration.converged) {
      report.status = compliance.compute_secant(report.configuration.positions);
      if (report.status == fem::StepStatus::kOk) {
        report.used = Linearisation::kSecant;
        return report;
      }
      report.note = fmt::format(
          "secant linearisation: the compliance at the target configuration failed ({}); "
          "linearised at rest",
          fem::to_string(report.status));
    } else {
      report.note =
          fmt::format("secant linearisation: the target configuration was not found ({}); linearised at rest",
                      report.configuration.message);
    }
  }
  report.status = compliance.compute_at_rest();
  return report;
}

void record_linearisation(GraspPlan& plan, const LinearisationReport& report) {
  plan.linearisation = report.used;
  plan.timing.target_configuration_ms = report.configuration.elapsed_ms;
  plan.timing.planning_ms += report.configuration.elapsed_ms;
  if (!report.note.empty()) plan.notes.push_back(report.note);
}

GraspPlan plan_grasps(const fem::Scene& scene, const FeatureTarget& target, const SelectionOptions& options) {
  CandidateCompliance compliance(scene, target.constraint_points());
  const LinearisationReport lin = linearise(scene, compliance, target, options);
  if (lin.status != fem::StepStatus::kOk) {
    throw core::InputError(fmt::format("{}: computing the candidate compliance failed: {}", scene_name(scene),
                                       fem::to_string(lin.status)));
  }
  GraspPlan plan = select_grasps(scene, compliance, target, options);
  record_linearisation(plan, lin);
  return plan;
}

}  // namespace softgrasp::planner
