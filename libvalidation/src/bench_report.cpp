// The benchmark's figures (BenchSummary) and files: the per-target CSV, the
// per-candidate history CSV, the summary as JSON and as a table.

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <ostream>
#include <utility>

#include "softgrasp/validation/bench_protocol.hpp"

namespace softgrasp::validation {
namespace {

// Nearest-rank percentile (p in [0, 1]) of a copy.
double percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const double rank = std::ceil(p * static_cast<double>(v.size()));
  const std::size_t i = static_cast<std::size_t>(std::clamp(rank, 1.0, static_cast<double>(v.size()))) - 1;
  return v[i];
}

double mean(const std::vector<double>& v) {
  if (v.empty()) return 0.0;
  double s = 0.0;
  for (const double x : v) s += x;
  return s / static_cast<double>(v.size());
}

std::string set_label(const BenchTrial& t, const std::vector<int>& set) {
  return tags_label(t.entry(set).tags);
}

std::string forces_text(const std::vector<Eigen::Vector3d>& forces) {
  std::string s;
  for (std::size_t i = 0; i < forces.size(); ++i) {
    s += fmt::format("{}{:.6g} {:.6g} {:.6g}", i ? "|" : "", forces[i].x(), forces[i].y(), forces[i].z());
  }
  return s;
}

}  // namespace

std::string tags_label(const std::vector<fem::Tag>& tags) {
  std::string s;
  for (std::size_t i = 0; i < tags.size(); ++i) s += fmt::format("{}{}", i ? "+" : "", tags[i]);
  return s;
}

BenchSummary summarize(const BenchRun& run) {
  BenchSummary s;
  s.label = run.label();
  s.trials = static_cast<int>(run.trials.size());
  s.requested_trials = std::max(run.requested_trials, s.trials);
  s.arms = run.arms;
  s.source = run.source;
  if (run.trials.empty()) return s;
  std::vector<double> pr, dr, pe, de, oe, plan_ms, plan_cpu_ms, oracle_ms, target_ms;
  std::vector<double> re, sr, se, sec_ms, sec_cpu_ms;
  int so = 0, sf = 0, s5 = 0, secant = 0;
  int po = 0, pf = 0, dob = 0, df = 0, of = 0, p5 = 0, d5 = 0, ro = 0, refined = 0;
  for (const BenchTrial& t : run.trials) {
    po += t.planner_choice == t.oracle_best;
    pf += t.planner_choice == t.forced;
    dob += t.distance_choice == t.oracle_best;
    df += t.distance_choice == t.forced;
    of += t.oracle_best == t.forced;
    pr.push_back(t.planner_regret());
    dr.push_back(t.distance_regret());
    p5 += pr.back() <= 1.05;
    d5 += dr.back() <= 1.05;
    pe.push_back(t.planner_entry().terminal_error);
    de.push_back(t.distance_entry().terminal_error);
    oe.push_back(t.oracle_entry().terminal_error);
    plan_ms.push_back(t.planning_ms);
    plan_cpu_ms.push_back(t.planning_cpu_ms);
    oracle_ms.push_back(t.oracle_ms);
    target_ms.push_back(t.target_ms);
    for (const OracleEntry& e : t.oracle) s.failed_runs += !e.ok;
    s.force_retries += t.retries;
    s.motion_cuts += t.motion_cuts;
    if (!t.refined_choice.empty()) {
      ++refined;
      ro += t.refined_choice == t.oracle_best;
      re.push_back(t.refined_entry().terminal_error);
    }
    if (!t.secant_choice.empty()) {
      ++secant;
      so += t.secant_choice == t.oracle_best;
      sf += t.secant_choice == t.forced;
      sr.push_back(t.secant_regret());
      s5 += sr.back() <= 1.05;
      se.push_back(t.secant_entry().terminal_error);
      sec_ms.push_back(t.secant_planning_ms);
      sec_cpu_ms.push_back(t.secant_planning_cpu_ms);
      s.secant_fallbacks += t.secant_fell_back;
    }
  }
  const double n = static_cast<double>(run.trials.size());
  s.planner_oracle_agreement = po / n;
  s.planner_forced_agreement = pf / n;
  s.distance_oracle_agreement = dob / n;
  s.distance_forced_agreement = df / n;
  s.oracle_forced_agreement = of / n;
  s.planner_regret_within_5pct = p5 / n;
  s.distance_regret_within_5pct = d5 / n;
  s.planner_regret_median = percentile(pr, 0.5);
  s.planner_regret_p95 = percentile(pr, 0.95);
  s.distance_regret_median = percentile(dr, 0.5);
  s.distance_regret_p95 = percentile(dr, 0.95);
  s.planner_mean_error = mean(pe);
  s.distance_mean_error = mean(de);
  s.oracle_mean_error = mean(oe);
  s.reduction_over_distance =
      s.distance_mean_error > 0.0 ? 1.0 - s.planner_mean_error / s.distance_mean_error : 0.0;
  s.oracle_reduction_over_distance =
      s.distance_mean_error > 0.0 ? 1.0 - s.oracle_mean_error / s.distance_mean_error : 0.0;
  // Reported only when every target has a refined choice (one refine_count per run).
  if (refined == s.trials) {
    s.refine_count = run.refine_count;
    s.refined_oracle_agreement = ro / n;
    s.refined_mean_error = mean(re);
    s.refined_reduction_over_distance =
        s.distance_mean_error > 0.0 ? 1.0 - s.refined_mean_error / s.distance_mean_error : 0.0;
  }
  // Reported only when every target judged the secant planner.
  if (secant == s.trials) {
    s.secant = true;
    s.secant_oracle_agreement = so / n;
    s.secant_forced_agreement = sf / n;
    s.secant_regret_within_5pct = s5 / n;
    s.secant_regret_median = percentile(sr, 0.5);
    s.secant_regret_p95 = percentile(sr, 0.95);
    s.secant_mean_error = mean(se);
    s.secant_reduction_over_distance =
        s.distance_mean_error > 0.0 ? 1.0 - s.secant_mean_error / s.distance_mean_error : 0.0;
    s.secant_planning_ms_median = percentile(sec_ms, 0.5);
    s.secant_planning_ms_p99 = percentile(sec_ms, 0.99);
    s.secant_planning_cpu_ms_median = percentile(sec_cpu_ms, 0.5);
    s.secant_planning_cpu_ms_p99 = percentile(sec_cpu_ms, 0.99);
  }
  s.planning_ms_median = percentile(plan_ms, 0.5);
  s.planning_ms_p99 = percentile(plan_ms, 0.99);
  s.planning_cpu_ms_median = percentile(plan_cpu_ms, 0.5);
  s.planning_cpu_ms_p99 = percentile(plan_cpu_ms, 0.99);
  s.oracle_ms_median = percentile(oracle_ms, 0.5);
  s.target_ms_median = percentile(target_ms, 0.5);
  return s;
}

const char* const kBenchCsvHeader =
    "trial,source,arms,forced,forces_N,retries,max_feature_disp_m,planner,distance,oracle,"
    "planner_es,distance_es,oracle_es,forced_es,planner_ef,distance_ef,oracle_ef,"
    "planner_regret,distance_regret,planner_oracle_rank,distance_oracle_rank,planner_predicted_ef,"
    "planning_ms,oracle_ms,target_ms,oracle_runs,failed_runs,planning_cpu_ms,motion_cuts,refined,refined_es,"
    "refined_ef,secant,secant_es,secant_ef,secant_regret,secant_planning_ms,secant_planning_cpu_ms,"
    "secant_fallback";

void write_bench_csv(std::ostream& out, const BenchRun& run) {
  out << kBenchCsvHeader << '\n';
  for (const BenchTrial& t : run.trials) {
    const OracleEntry& p = t.planner_entry();
    const OracleEntry& d = t.distance_entry();
    const OracleEntry& o = t.oracle_entry();
    const double forced_es = t.forced.empty() ? std::nan("") : t.entry(t.forced).terminal_mean_error;
    int failed = 0;
    for (const OracleEntry& e : t.oracle) failed += !e.ok;
    out << fmt::format(
        "{},{},{},{},{},{},{:.6g},{},{},{},{:.6e},{:.6e},{:.6e},{:.6e},{:.6e},{:.6e},{:.6e},{:.6g},{:.6g},"
        "{},{},{:.6e},{:.4f},{:.1f},{:.1f},{},{},{:.4f},{},{},{:.6e},{:.6e},{},{:.6e},{:.6e},{:.6g},{:.4f},"
        "{:.4f},{}\n",
        t.index, to_string(t.source), run.arms, t.forced.empty() ? "" : set_label(t, t.forced),
        forces_text(t.forces), t.retries, t.max_feature_displacement, set_label(t, t.planner_choice),
        set_label(t, t.distance_choice), set_label(t, t.oracle_best), p.terminal_mean_error,
        d.terminal_mean_error, o.terminal_mean_error, forced_es, p.terminal_error, d.terminal_error,
        o.terminal_error, t.planner_regret(), t.distance_regret(), t.planner_oracle_rank,
        t.distance_oracle_rank, t.planner_predicted_error, t.planning_ms, t.oracle_ms, t.target_ms,
        t.oracle.size(), failed, t.planning_cpu_ms, t.motion_cuts,
        t.refined_choice.empty() ? "" : set_label(t, t.refined_choice),
        t.refined_choice.empty() ? std::nan("") : t.refined_entry().terminal_mean_error,
        t.refined_choice.empty() ? std::nan("") : t.refined_entry().terminal_error,
        t.secant_choice.empty() ? "" : set_label(t, t.secant_choice),
        t.secant_choice.empty() ? std::nan("") : t.secant_entry().terminal_mean_error,
        t.secant_choice.empty() ? std::nan("") : t.secant_entry().terminal_error,
        t.secant_choice.empty() ? std::nan("") : t.secant_regret(),
        t.secant_choice.empty() ? std::nan("") : t.secant_planning_ms,
        t.secant_choice.empty() ? std::nan("") : t.secant_planning_cpu_ms,
        t.secant_choice.empty() ? 0 : static_cast<int>(t.secant_fell_back));
  }
}

const char* const kHistoryCsvHeader = "trial,nodes,step,error,planner,distance,oracle,forced,secant";

void write_history_csv(std::ostream& out, const BenchRun& run) {
  out << kHistoryCsvHeader << '\n';
  for (const BenchTrial& t : run.trials) {
    for (const OracleEntry& e : t.oracle) {
      const std::string label = tags_label(e.tags);
      const int p = e.candidates == t.planner_choice;
      const int d = e.candidates == t.distance_choice;
      const int o = e.candidates == t.oracle_best;
      const int f = e.candidates == t.forced;
      const int sc = e.candidates == t.secant_choice;
      for (std::size_t k = 0; k < e.history.size(); ++k) {
        out << fmt::format("{},{},{},{:.6e},{},{},{},{},{}\n", t.index, label, k, e.history[k], p, d, o, f,
                           sc);
      }
    }
  }
}

namespace {

using Json = nlohmann::ordered_json;

Json summary_object(const BenchSummary& s) {
  Json j = {{"label", s.label},
            {"source", to_string(s.source)},
            {"arms", s.arms},
            {"trials", s.trials},
            {"failed_runs", s.failed_runs},
            {"force_retries", s.force_retries},
            {"motion_cuts", s.motion_cuts},
            {"refine_count", s.refine_count},
            {"secant", s.secant ? 1 : 0},
            {"secant_fallbacks", s.secant_fallbacks}};
  const std::pair<const char*, double> figures[] = {
      {"planner_oracle_agreement", s.planner_oracle_agreement},
      {"planner_forced_agreement", s.planner_forced_agreement},
      {"distance_oracle_agreement", s.distance_oracle_agreement},
      {"distance_forced_agreement", s.distance_forced_agreement},
      {"oracle_forced_agreement", s.oracle_forced_agreement},
      {"planner_regret_within_5pct", s.planner_regret_within_5pct},
      {"distance_regret_within_5pct", s.distance_regret_within_5pct},
      {"planner_regret_median", s.planner_regret_median},
      {"planner_regret_p95", s.planner_regret_p95},
      {"distance_regret_median", s.distance_regret_median},
      {"distance_regret_p95", s.distance_regret_p95},
      {"planner_mean_error_m2", s.planner_mean_error},
      {"distance_mean_error_m2", s.distance_mean_error},
      {"oracle_mean_error_m2", s.oracle_mean_error},
      {"reduction_over_distance", s.reduction_over_distance},
      {"oracle_reduction_over_distance", s.oracle_reduction_over_distance},
      {"planning_ms_median", s.planning_ms_median},
      {"planning_ms_p99", s.planning_ms_p99},
      {"planning_cpu_ms_median", s.planning_cpu_ms_median},
      {"planning_cpu_ms_p99", s.planning_cpu_ms_p99},
      {"oracle_ms_median", s.oracle_ms_median},
      {"target_ms_median", s.target_ms_median},
      {"refined_oracle_agreement", s.refined_oracle_agreement},
      {"refined_mean_error_m2", s.refined_mean_error},
      {"refined_reduction_over_distance", s.refined_reduction_over_distance},
      {"secant_oracle_agreement", s.secant_oracle_agreement},
      {"secant_forced_agreement", s.secant_forced_agreement},
      {"secant_regret_within_5pct", s.secant_regret_within_5pct},
      {"secant_regret_median", s.secant_regret_median},
      {"secant_regret_p95", s.secant_regret_p95},
      {"secant_mean_error_m2", s.secant_mean_error},
      {"secant_reduction_over_distance", s.secant_reduction_over_distance},
      {"secant_planning_ms_median", s.secant_planning_ms_median},
      {"secant_planning_ms_p99", s.secant_planning_ms_p99},
      {"secant_planning_cpu_ms_median", s.secant_planning_cpu_ms_median},
      {"secant_planning_cpu_ms_p99", s.secant_planning_cpu_ms_p99}};
  // A figure without data (no trial had it) is 0, not null: the plot script
  // does arithmetic on every field.
  for (const auto& [key, value] : figures) j[key] = std::isfinite(value) ? value : 0.0;
  return j;
}

std::string dump(const Json& j, int indent) {
  return j.dump(indent, ' ', false, Json::error_handler_t::replace);
}

}  // namespace

std::string summary_json(const BenchSummary& s) { return dump(summary_object(s), -1); }

std::string summaries_json(const std::vector<BenchSummary>& summaries) {
  Json all = Json::array();
  for (const BenchSummary& s : summaries) all.push_back(summary_object(s));
  return dump(all, 2);
}

std::string summary_table(const std::vector<BenchSummary>& summaries) {
  std::string t = fmt::format(
      "{:<26} {:>7} {:>8} {:>8} {:>8} {:>8} {:>9} {:>9} {:>8} {:>8} {:>8} {:>8} {:>8} {:>8} {:>9} {:>9} "
      "{:>9} {:>10} {:>10}\n",
      "run", "N", "agr.orc", "agr.frc", "reg<=1.05", "dist.orc", "regret.md", "regret.95", "red.dist",
      "red.orc", "agr.ref", "red.ref", "agr.sec", "red.sec", "plan.md", "plan.p99", "cpu.md", "sec.cpu.md",
      "oracle.md");
  for (const BenchSummary& s : summaries) {
    const std::string n = s.trials == s.requested_trials ? fmt::format("{}", s.trials)
                                                         : fmt::format("{}/{}", s.trials, s.requested_trials);
    const auto share = [](bool shown, double v) {
      return shown ? fmt::format("{:>7.1f}%", 100.0 * v) : fmt::format("{:>8}", "-");
    };
    const std::string secant_cpu =
        s.secant ? fmt::format("{:>8.1f}ms", s.secant_planning_cpu_ms_median) : fmt::format("{:>10}", "-");
    t += fmt::format(
        "{:<26} {:>7} {:>7.1f}% {:>7.1f}% {:>8.1f}% {:>7.1f}% {:>9.3f} {:>9.3f} {:>7.1f}% {:>7.1f}% {} {} {} "
        "{} "
        "{:>7.3f}ms "
        "{:>7.3f}ms {:>7.3f}ms {} {:>8.0f}ms\n",
        s.label, n, 100.0 * s.planner_oracle_agreement, 100.0 * s.planner_forced_agreement,
        100.0 * s.planner_regret_within_5pct, 100.0 * s.distance_oracle_agreement, s.planner_regret_median,
        s.planner_regret_p95, 100.0 * s.reduction_over_distance, 100.0 * s.oracle_reduction_over_distance,
        share(s.refine_count > 0, s.refined_oracle_agreement),
        share(s.refine_count > 0, s.refined_reduction_over_distance),
        share(s.secant, s.secant_oracle_agreement), share(s.secant, s.secant_reduction_over_distance),
        s.planning_ms_median, s.planning_ms_p99, s.planning_cpu_ms_median, secant_cpu, s.oracle_ms_median);
  }
  return t;
}

}  // namespace softgrasp::validation
