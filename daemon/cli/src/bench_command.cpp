// `softgrasp bench planner`: the paper's §5.2 protocol, reproducible
// (planner/bench_protocol.hpp, docs/bench/planner.md). For each scene, arms
// and target source: random forced targets, the planner's and the distance
// baseline's choices, the exhaustive closed-loop oracle; writes per run
// DIR/<scene>_<k>arm_<source>.csv (one row per target),
// ..._histories.csv (every candidate's e_f history), ..._summary.json, and
// for the whole invocation DIR/summary.txt and DIR/summary.json; then calls
// the plot script (plot_planner_bench.py in the data directory, data_dir.hpp)
// for the PNG plots.

#include <fmt/core.h>

#include <cstdio>
#include <cstdlib>
#include <ostream>
#include <string>
#include <vector>

#include "commands.hpp"
#include "data_dir.hpp"
#include "loop_options.hpp"
#include "output_file.hpp"
#include "softgrasp/core/error.hpp"
#include "softgrasp/fem/scene.hpp"
#include "softgrasp/validation/bench_protocol.hpp"
#include "softgrasp/validation/calculix.hpp"
#include "target_input.hpp"

namespace softgrasp::cli {
namespace {

std::vector<int> arms_list(BenchArms arms) {
  switch (arms) {
    case BenchArms::kOne:
      return {1};
    case BenchArms::kTwo:
      return {2};
    case BenchArms::kBoth:
      break;
  }
  return {1, 2};
}

std::vector<validation::TargetSource> source_list(BenchSource source) {
  switch (source) {
    case BenchSource::kLibfem:
      return {validation::TargetSource::kLibfem};
    case BenchSource::kCalculix:
      return {validation::TargetSource::kCalculix};
    case BenchSource::kBoth:
      break;
  }
  return {validation::TargetSource::kLibfem, validation::TargetSource::kCalculix};
}

void write_file(const std::filesystem::path& path, const std::string& text) {
  write_output_file(path, "--out", [&](std::ostream& out) { out << text; });
}

template <typename Writer>
void write_stream(const std::filesystem::path& path, const validation::BenchRun& run, Writer writer) {
  write_output_file(path, "--out", [&](std::ostream& out) { writer(out, run); });
}

std::string shell_quote(const std::string& s) {
  std::string q = "'";
  for (const char c : s) {
    if (c == '\'') {
      q += "'\\''";
    } else {
      q += c;
    }
  }
  return q + "'";
}

std::filesystem::path plot_script(const BenchPlannerOptions& options) {
  if (options.plot_script) return *options.plot_script;
  return default_plot_script();
}

// Runs the plot script on `dir`; false (with the reason on stderr) if
// python3, matplotlib or the script is missing or the script fails.
bool make_plots(const BenchPlannerOptions& options) {
  const std::filesystem::path script = plot_script(options);
  if (!std::filesystem::exists(script)) {
    fmt::print(stderr, "softgrasp bench planner: no plots: {} not found (the CSV files are written)\n",
               script.string());
    return false;
  }
  // The first python3 on PATH may be a private one (pyenv) without
  // matplotlib; Debian's python3-matplotlib is in /usr/bin/python3.
  std::string python;
  for (const char* candidate : {"python3", "/usr/bin/python3"}) {
    const std::string probe = fmt::format("{} -c 'import matplotlib' >/dev/null 2>&1", candidate);
    if (std::system(probe.c_str()) == 0) {
      python = candidate;
      break;
    }
  }
  if (python.empty()) {
    fmt::print(
        stderr,
        "softgrasp bench planner: no plots: python3 with matplotlib is missing (Debian: apt-get install "
        "python3-matplotlib); the CSV files are written\n");
    return false;
  }
  const std::string cmd =
      fmt::format("{} {} {}", python, shell_quote(script.string()), shell_quote(options.out.string()));
  if (std::system(cmd.c_str()) != 0) {
    fmt::print(stderr, "softgrasp bench planner: the plot script failed: {}\n", cmd);
    return false;
  }
  return true;
}

}  // namespace

int run_bench_planner(const BenchPlannerOptions& options) {
  try {
    const std::vector<int> arms = arms_list(options.arms);
    const std::vector<validation::TargetSource> sources =
        options.target_keypoints ? std::vector<validation::TargetSource>{validation::TargetSource::kFile}
                                 : source_list(options.source);
    const sim::ClosedLoopOptions loop = closed_loop_options(options.loop);
    for (const validation::TargetSource s : sources) {
      if (s == validation::TargetSource::kCalculix && !validation::calculix_available()) {
        throw core::InputError(
            fmt::format("--source calculix: the CalculiX executable '{}' was not found (set "
                        "SOFTGRASP_CCX or install calculix-ccx)",
                        validation::default_calculix_executable()));
      }
    }
    std::vector<std::filesystem::path> scenes = options.scenes;
    if (scenes.empty()) scenes = {"config/scenes/liver.yaml", "config/scenes/tissue.yaml"};
    prepare_output_directory(options.out, "--out");

    std::vector<validation::BenchSummary> summaries;
    for (const std::filesystem::path& scene_path : scenes) {
      const fem::Scene scene = fem::load_scene(scene_path);
      for (const int k : arms) {
        for (const validation::TargetSource source : sources) {
          validation::BenchOptions bo;
          bo.trials = (k == 2 && options.dual_trials > 0) ? options.dual_trials : options.trials;
          bo.first_trial = options.first_trial;
          bo.seed = options.seed;
          bo.arms = k;
          bo.source = source;
          bo.loop = loop;
          bo.calculix_dir = options.out / "ccx";
          bo.time_budget_s = options.time_budget;
          bo.forces.max_feature_motion_fraction = options.max_feature_motion;
          bo.refine_count = options.refine_count;
          if (options.oracle_from) bo.oracle_from = *options.oracle_from;
          validation::BenchRun run;
          const std::string what = fmt::format("{} {}-arm {}", scene.name, k, validation::to_string(source));
          if (source == validation::TargetSource::kFile) {
            const TargetInput input = load_target_input(scene, options.target_keypoints, std::nullopt);
            fmt::print(stderr, "softgrasp bench planner: {}: {} ({} oracle runs) ...\n", what,
                       input.target.source,
                       k == 1 ? scene.candidate_nodes.size()
                              : scene.candidate_nodes.size() * (scene.candidate_nodes.size() - 1) / 2);
            std::fflush(stderr);
            run.scene_name = scene.name;
            run.scene_path = scene.path;
            run.arms = k;
            run.source = source;
            run.seed = options.seed;
            run.num_candidates = static_cast<int>(scene.candidate_nodes.size());
            run.num_features = input.target.size();
            run.refine_count = bo.refine_count;
            run.trials.push_back(validation::evaluate_target(scene, input.target, {}, bo));
            run.trials.back().source = source;
          } else {
            fmt::print(stderr, "softgrasp bench planner: {}: {} targets, seed {}, oracle over every {} ...\n",
                       what, bo.trials, bo.seed, k == 1 ? "candidate" : "pair");
            std::fflush(stderr);
            run = validation::run_planner_bench(scene, bo, [&](int done, int total, double ms) {
              const double eta = ms / done * (total - done) / 1000.0;
              fmt::print(stderr,
                         "softgrasp bench planner: {}: target {}/{}, {:.1f} s elapsed, ~{:.0f} s left\n",
                         what, done, total, ms / 1000.0, eta);
              std::fflush(stderr);
            });
          }
          const std::string label = run.label();
          write_stream(options.out / (label + ".csv"), run, validation::write_bench_csv);
          write_stream(options.out / (label + "_histories.csv"), run, validation::write_history_csv);
          summaries.push_back(validation::summarize(run));
          write_file(options.out / (label + "_summary.json"),
                     validation::summary_json(summaries.back()) + "\n");
          // (A file target is one trial by construction, not a budget cut.)
          if (source != validation::TargetSource::kFile && static_cast<int>(run.trials.size()) < bo.trials) {
            fmt::print(stderr,
                       "softgrasp bench planner: {}: time budget of {:.0f} s spent: {} of {} targets run\n",
                       what, bo.time_budget_s, run.trials.size(), bo.trials);
          }
          fmt::print(stderr, "softgrasp bench planner: {}: wrote {}\n", what,
                     (options.out / (label + ".csv")).string());
        }
      }
    }

    write_file(options.out / "summary.json", validation::summaries_json(summaries) + "\n");
    const std::string table = validation::summary_table(summaries);
    write_file(options.out / "summary.txt", table);
    fmt::print("{}", table);
    fmt::print(
        "agr.orc / agr.frc: planner's top-1 = oracle's best / = the forced node(s); reg<=1.05: share with "
        "e_s(planner) <= 1.05 e_s(oracle); dist.orc: distance baseline = oracle; regret = e_s(planner) / "
        "e_s(oracle); red.dist / red.orc: 1 - mean e_f(planner or oracle) / mean e_f(distance); agr.ref / "
        "red.ref: the same for the refined planner (best of the planner's first --refine-count by the closed "
        "loop); agr.sec / red.sec: the same for the secant planner (plan --linearisation secant); plan / "
        "cpu: "
        "W at rest + selection + ranking, wall / CPU; sec.cpu: the secant planner's CPU time (estimate of "
        "the "
        "target configuration included); oracle: every closed loop of one "
        "target{}\n",
        options.oracle_from ? fmt::format(" (read back from {})", options.oracle_from->string())
                            : std::string());
    fmt::print("files in {}\n", options.out.string());
    if (!options.no_plots && make_plots(options)) fmt::print("plots in {} (*.png)\n", options.out.string());
    return kExitOk;
  } catch (...) {
    return report_exception("bench planner");
  }
}

}  // namespace softgrasp::cli
