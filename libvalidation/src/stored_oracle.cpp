#include "softgrasp/validation/stored_oracle.hpp"

#include <fmt/format.h>

#include <algorithm>

#include "softgrasp/core/error.hpp"
#include "softgrasp/core/line_scanner.hpp"
#include "softgrasp/core/text.hpp"

namespace softgrasp::validation {
namespace {

/// Column index of `name` in a header, or a core::InputError naming the file.
std::size_t column(const std::vector<std::string>& header, const std::string& name,
                   const std::filesystem::path& file) {
  const auto it = std::find(header.begin(), header.end(), name);
  if (it == header.end()) {
    throw core::InputError(
        fmt::format("{}: no column '{}' in the header (not a softgrasp bench file?)", file.string(), name));
  }
  return static_cast<std::size_t>(it - header.begin());
}

/// A data row: its picked fields, its line (for messages).
struct Row {
  std::vector<std::string> fields;
  const core::LineScanner& line;

  /// Field `i` as a number; `what` names it.
  [[nodiscard]] double number(std::size_t i, std::string_view what) const {
    const auto v = core::parse_real(fields[i]);
    if (!v) line.fail(fmt::format("{}: expected a number, got {}", what, core::quote_token(fields[i])));
    return *v;
  }
};

/// A bench CSV has a row per target and method: a few MB for the longest protocol.
constexpr std::size_t kMaxBenchFileBytes = 64 * core::kMiB;

/// Calls row(Row) for each data row of a CSV file, with `columns` resolved
/// to their indices in the header (Row::fields[i] for columns[i]); a row
/// with fewer fields than the header is an error.
template <typename Visit>
void for_each_row(const std::filesystem::path& file, const std::vector<std::string>& columns, Visit&& visit) {
  const std::string text =
      core::read_file(file, "bench file (expected the output of an earlier run)", kMaxBenchFileBytes);
  core::LineScanner s(text, file.string(), {.fields = core::Fields::kCommas});
  std::vector<std::string> header;
  if (s.next()) header.assign(s.tokens().begin(), s.tokens().end());
  std::vector<std::size_t> cols;
  for (const std::string& c : columns) cols.push_back(column(header, c, file));
  while (s.next()) {
    const auto f = s.tokens();
    if (f.size() < header.size()) s.fail(fmt::format("{} fields, expected {}", f.size(), header.size()));
    Row row{{}, s};
    for (const std::size_t c : cols) row.fields.emplace_back(f[c]);
    visit(row);
  }
}

}  // namespace

StoredOracle load_stored_oracle(const std::filesystem::path& dir, const std::string& label) {
  StoredOracle s;
  s.csv = dir / (label + ".csv");
  s.histories_csv = dir / (label + "_histories.csv");
  for_each_row(s.csv, {"trial", "forced", "oracle_ms"}, [&](const Row& r) {
    StoredTrial& t = s.trials[static_cast<int>(r.number(0, "trial"))];
    t.forced = r.fields[1];
    t.oracle_ms = r.number(2, "oracle_ms");
  });
  for_each_row(s.histories_csv, {"trial", "nodes", "step", "error"}, [&](const Row& r) {
    const int trial = static_cast<int>(r.number(0, "trial"));
    const auto it = s.trials.find(trial);
    if (it == s.trials.end())
      r.line.fail(fmt::format("trial {} is not in {}", trial, s.csv.filename().string()));
    std::vector<double>& h = it->second.histories[r.fields[1]];
    const int step = static_cast<int>(r.number(2, "step"));
    if (step != static_cast<int>(h.size())) {
      r.line.fail(fmt::format("step {} of {} follows step {} (rows out of order)", step, r.fields[1],
                              static_cast<int>(h.size()) - 1));
    }
    h.push_back(r.number(3, "error"));
  });
  return s;
}

sim::LoopStop stored_stop(const std::vector<double>& h, int num_features, const sim::ClosedLoopOptions& loop,
                          const std::string& where) {
  if (h.empty()) throw core::InputError(fmt::format("{}: empty history", where));
  const double nf = static_cast<double>(num_features);
  // The files keep 7 significant digits, so a comparison the run made on
  // the exact values may come out the other way on the stored ones. `slack`
  // (relative) widens the rule at the last observation (it did fire there)
  // and narrows it before (it did not fire there): 10 × the rounding.
  constexpr double kRounding = 5e-7;
  const auto rule = [&](std::size_t k, double slack) -> std::optional<sim::LoopStop> {
    if (h[k] / nf <= loop.converged_mean_error * (1.0 + slack)) return sim::LoopStop::kConverged;
    const int steps = static_cast<int>(k);
    if (steps >= loop.window) {
      const double best_now = *std::min_element(h.begin(), h.begin() + static_cast<std::ptrdiff_t>(k) + 1);
      const double best_before =
          *std::min_element(h.begin(), h.begin() + static_cast<std::ptrdiff_t>(k) + 1 - loop.window);
      if (best_before - best_now <= (loop.tolerance + slack) * best_before) return sim::LoopStop::kStalled;
    }
    if (steps >= loop.max_steps) return sim::LoopStop::kMaxSteps;
    return std::nullopt;
  };
  for (std::size_t k = 0; k + 1 < h.size(); ++k) {
    if (rule(k, -10.0 * kRounding)) {
      throw core::InputError(
          fmt::format("{}: the stopping rule fires at step {} of {}: the stored run used other loop options "
                      "(--max-steps, window, tolerance) than this one",
                      where, k, h.size() - 1));
    }
  }
  return rule(h.size() - 1, 10.0 * kRounding).value_or(sim::LoopStop::kWorldFailed);
}

std::vector<OracleEntry> stored_entries(const StoredOracle& stored, const fem::Scene& scene, int index,
                                        int arms, int num_features, const std::string& forced_label,
                                        const sim::ClosedLoopOptions& loop, bool keep_histories,
                                        double& oracle_ms) {
  const auto it = stored.trials.find(index);
  if (it == stored.trials.end()) {
    throw core::InputError(fmt::format("{}: no trial {} (the stored run has {} trials)", stored.csv.string(),
                                       index, stored.trials.size()));
  }
  const StoredTrial& t = it->second;
  if (t.forced != forced_label) {
    throw core::InputError(
        fmt::format("{}: trial {} was forced at {}, this run's target at {}: not the same seed, "
                    "scene or source",
                    stored.csv.string(), index, t.forced, forced_label));
  }
  oracle_ms = t.oracle_ms;
  std::vector<OracleEntry> out;
  for (std::vector<int>& set : candidate_sets(static_cast<int>(scene.candidate_nodes.size()), arms)) {
    OracleEntry e;
    for (const int c : set) {
      e.tags.push_back(
          scene.mesh.node_tags[static_cast<std::size_t>(scene.candidate_nodes[static_cast<std::size_t>(c)])]);
    }
    e.candidates = std::move(set);
    const std::string label = tags_label(e.tags);
    const auto h = t.histories.find(label);
    if (h == t.histories.end()) {
      throw core::InputError(fmt::format("{}: trial {} has no run for candidate set {}",
                                         stored.histories_csv.string(), index, label));
    }
    e.stop = stored_stop(h->second, num_features, loop,
                         fmt::format("{}: trial {}, set {}", stored.histories_csv.string(), index, label));
    e.ok = e.stop != sim::LoopStop::kWorldFailed && e.stop != sim::LoopStop::kControllerFailed;
    e.terminal_error = h->second.back();
    e.terminal_mean_error = e.terminal_error / static_cast<double>(num_features);
    e.steps = static_cast<int>(h->second.size()) - 1;
    if (keep_histories) e.history = h->second;
    out.push_back(std::move(e));
  }
  return out;
}

}  // namespace softgrasp::validation
