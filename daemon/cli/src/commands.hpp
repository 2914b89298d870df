#pragma once
// The `softgrasp` subcommands as plain functions on plain option structs, so
// that only main.cpp sees CLI11 and each command stays testable on its own.
// Each returns the process exit code (see ExitCode). main.cpp has checked
// every number against its range (option_ranges.hpp) and every choice;
// what needs a file (a node tag, K <= the candidates) the command checks.

#include <array>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "softgrasp/core/error.hpp"
#include "softgrasp/fem/material.hpp"
#include "softgrasp/messages/samples.hpp"
#include "softgrasp/planner/choices.hpp"
#include "softgrasp/sim/controller_update.hpp"

namespace softgrasp::cli {

enum ExitCode : int {
  kExitOk = 0,
  /// Command line not understood: an unknown option, a choice that is not
  /// one, a number outside its range (CLI11 uses 105-ish codes; we map to 2).
  kExitUsage = 2,
  /// A user input (mesh, scene, target, output path, a --load) is wrong;
  /// message on stderr naming the file or option.
  kExitInput = 3,
  /// The computation did not succeed (e.g. the nonlinear solve diverged,
  /// out of memory), or the daemon rejected a command or goal.
  kExitFailed = 4,
  /// No daemon answered in time (monitor/cmd/goal --timeout).
  kExitTimeout = 5,
};

/// Call inside a `catch (...)`: prints the exception as "softgrasp COMMAND:
/// ..." ("softgrasp: ..." for an empty command) on stderr and returns its
/// exit code (core::InputError and filesystem errors: kExitInput, the
/// message names the file and field; std::bad_alloc: kExitFailed, "failed:
/// out of memory"; anything else, any type: kExitFailed). Never throws.
int report_exception(std::string_view command) noexcept;

struct MeshInfoOptions {
  std::filesystem::path mesh;
};
int run_mesh_info(const MeshInfoOptions& options);

struct SolveOptions {
  std::filesystem::path scene;
  /// "TAG:FX,FY,FZ" (N), one per loaded node.
  std::vector<std::string> loads;
  /// Overrides the scene's material model when set.
  std::optional<fem::MaterialModel> material;
  std::optional<std::filesystem::path> vtu_out;
  std::optional<std::filesystem::path> csv_out;
  int load_steps = 0;  // 0: the solver's default
};
int run_solve(const SolveOptions& options);

/// Options of the closed loop shared by `plan --refine` and `simulate`.
struct LoopCliOptions {
  /// World material law.
  fem::MaterialModel world_material = fem::MaterialModel::kNeoHookean;
  /// World E = this × the scene's E.
  double world_stiffness = 1.0;
  int max_steps = 100;
  /// Per-step grasp motion bound (m); 0: a quarter of the mean edge length.
  double step_bound = 0.0;
  /// Eq. 9 on the controller's model (the paper) or the world's positions (an oracle).
  sim::ControllerUpdate controller_update = sim::ControllerUpdate::kModelPropagation;
  /// Halve the step bound each time e_f rises (not the paper's control).
  bool adaptive_step = false;
};

struct PlanOptions {
  std::filesystem::path scene;
  std::optional<std::filesystem::path> target_keypoints;
  std::optional<std::filesystem::path> target_cloud;
  int arms = 1;
  planner::GraspMethod method = planner::GraspMethod::kAutomatic;
  planner::Linearisation linearisation = planner::Linearisation::kRest;
  /// Re-rank the best M entries by closed-loop simulation (0: off).
  int refine = 0;
  /// Per-candidate force bound (N), 0: none.
  double force_bound = 0.0;
  /// Ranking entries shown in the human output (JSON has all).
  int top = 10;
  bool json = false;
  LoopCliOptions loop;
};
int run_plan(const PlanOptions& options);

struct SimulateOptions {
  std::filesystem::path scene;
  std::optional<std::filesystem::path> target_keypoints;
  std::optional<std::filesystem::path> target_cloud;
  /// TAG or TAG,TAG: mesh node tags of the grasp points.
  std::string grasp;
  bool json = false;
  LoopCliOptions loop;
};
int run_simulate(const SimulateOptions& options);

/// `bench planner --arms`: single-arm runs, dual-arm runs or both; the names in the enum's order.
enum class BenchArms : std::uint8_t { kOne, kTwo, kBoth };
inline constexpr std::array<std::string_view, 3> kBenchArmsNames{"1", "2", "both"};

/// `bench planner --source`: who makes the targets.
enum class BenchSource : std::uint8_t { kLibfem, kCalculix, kBoth };
inline constexpr std::array<std::string_view, 3> kBenchSourceNames{"libfem", "calculix", "both"};

/// `softgrasp bench planner` (docs/bench/planner.md).
struct BenchPlannerOptions {
  /// Scene YAMLs; empty: config/scenes/liver.yaml and tissue.yaml.
  std::vector<std::filesystem::path> scenes;
  /// Targets per run, and for dual-arm runs (0: as trials).
  int trials = 10;
  int dual_trials = 0;
  /// Trial i draws from (seed, first_trial + i).
  int first_trial = 0;
  std::uint64_t seed = 1;
  BenchArms arms = BenchArms::kOne;
  BenchSource source = BenchSource::kLibfem;
  /// Evaluate this key-point target instead of random ones (no forced node).
  std::optional<std::filesystem::path> target_keypoints;
  std::filesystem::path out = "out/bench/planner";
  bool no_plots = false;
  std::optional<std::filesystem::path> plot_script;
  /// Per-run wall-time budget (s); 0: none.
  double time_budget = 0.0;
  /// Bound on a target's feature motion (fraction of the bounding-box
  /// diagonal; 0: none) and the refined planner's M (0: not reported);
  /// the defaults are validation::ForceDraw's and validation::BenchOptions'.
  double max_feature_motion = 0.16;
  int refine_count = 5;
  /// An earlier run's output directory whose oracle is read back.
  std::optional<std::filesystem::path> oracle_from;
  /// The oracle's closed loop.
  LoopCliOptions loop;
};
int run_bench_planner(const BenchPlannerOptions& options);

/// DDS endpoint of `monitor`, `cmd` and `goal` (docs/topics.md).
struct DdsCliOptions {
  /// Cyclone XML (--dds-config); "" = CYCLONEDDS_URI, else Cyclone's defaults.
  std::string config;
  std::uint32_t domain = 0;
  /// Topic prefix: the daemon's dds.topic_prefix.
  std::string prefix = "softgrasp";
};

struct MonitorOptions {
  DdsCliOptions dds;
  bool once = false;       ///< print one view, then exit
  int count = 0;           ///< print N views, then exit (0: until Ctrl-C / timeout)
  double timeout_s = 0.0;  ///< stop after this long (0: none) [s]
};
int run_monitor(const MonitorOptions& options);

struct CmdOptions {
  DdsCliOptions dds;
  messages::CommandKind command = messages::CommandKind::kPlan;
  double timeout_s = 5.0;  ///< for a daemon to match and reply [s]
};
int run_cmd(const CmdOptions& options);

struct GoalOptions {
  DdsCliOptions dds;
  std::optional<std::filesystem::path> target_keypoints;
  std::optional<std::filesystem::path> target_cloud;
  int arms = 1;
  /// The selection method; none: the daemon's control.default_method.
  std::optional<planner::GraspMethod> method;
  double timeout_s = 5.0;  ///< for a daemon to match and answer (accepted or rejected) [s]
};
int run_goal(const GoalOptions& options);

}  // namespace softgrasp::cli
