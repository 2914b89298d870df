// Cost of one ControlCycle::step() on the shipped liver scene (1,330 tets,
// 75 features, one grasp) in manipulating mode, the figure behind the 1 kHz
// loop target (docs/bench/loop.md):
//   Sync/1        refactorisation + W/J in every tick (synchronous mode)
//   Async         the ComplianceUpdater thread refactorises; the tick takes
//                 the newest snapshot (what softgraspd runs)
//   UpdaterWork   one snapshot computation (the updater's work per snapshot)
// Counters: p50/p99/max per tick [us] measured around step() only, and for
// Async the snapshots swapped in per 1000 ticks.
//
//   build/<dir>/daemon/loop/loop_bench --benchmark_min_time=2

#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <memory>
#include <thread>
#include <vector>

#include "softgrasp/fem/scene.hpp"
#include "softgrasp/loop/compliance_updater.hpp"
#include "softgrasp/loop/control_cycle.hpp"

namespace softgrasp::loop {
namespace {

const fem::Scene& liver() {
  static const fem::Scene scene =
      fem::load_scene(std::filesystem::path(SOFTGRASP_SOURCE_DIR) / "config/scenes/liver.yaml");
  return scene;
}

ipc::Vec3 vec(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

// A cell stand-in: the arm follows exactly, the camera reports the rest
// shape every tick (so the error never vanishes and the loop keeps working).
struct Rig {
  explicit Rig(const CycleConfig& config)
      : scene(liver()),
        cycle(scene, CycleSetup{{scene.candidate_nodes.at(9)}, {}}, config),
        goal(std::make_unique<messages::Goal>()),
        out(std::make_unique<CycleOutputs>()) {
    period_ns = static_cast<std::int64_t>(config.period_s * 1e9);
    arm.gripper_position_m = vec(cycle.grasp_point_cell(0));
    arm.driver_state = ipc::DriverState::kReady;
    obs.count = static_cast<std::uint32_t>(cycle.num_features());
    for (int i = 0; i < cycle.num_features(); ++i) {
      const auto k = static_cast<std::size_t>(i);
      const fem::Index n = scene.feature_nodes[k];
      obs.key_points[k].id = cycle.feature_ids()[k];
      obs.key_points[k].valid = 1;
      obs.key_points[k].position_m = vec(scene.mesh.nodes.col(n));
      goal->key_point_target_m[k] = vec(scene.mesh.nodes.col(n) + Eigen::Vector3d(0.002, -0.001, 0.01));
    }
    goal->key_point_count = obs.count;
    goal->arm_count = 1;
    plan.arm_count = 1;
    plan.chosen_nodes[0] = cycle.grasp_ids()[0];
    in.goal = goal.get();
    in.goal_sequence = 2;
    in.plan = &plan;
    in.plan_sequence = 2;
    in.command = &command;
    in.observation = &obs;
    in.observation_status = InputStatus::kFresh;
    in.arm[0] = &arm;
    in.arm_status[0] = InputStatus::kFresh;
    tick();
    command.kind = messages::CommandKind::kStart;
    in.command_sequence = 2;
    for (int k = 0; k < 5000 && cycle.mode() != messages::Mode::kManipulating; ++k) tick();
  }

  void tick() {
    now_ns += period_ns;
    obs.capture_time_ns = now_ns;
    ++obs.frame_id;
    arm.time_ns = now_ns;
    in.now_ns = now_ns;
    cycle.step(in, *out);
    const ipc::GripperCommand& c = out->commands[0];
    if (c.mode == ipc::CommandMode::kMove) arm.gripper_position_m = c.position_m;
    if (c.gripper == ipc::GripperAction::kClose) arm.grasp_state = ipc::GraspState::kGrasped;
  }

  const fem::Scene& scene;
  ControlCycle cycle;
  std::unique_ptr<messages::Goal> goal;
  messages::GraspPlan plan{};
  messages::Command command{};
  ipc::KeyPointObservation obs{};
  ipc::ArmState arm{};
  CycleInputs in{};
  std::unique_ptr<CycleOutputs> out;
  std::int64_t now_ns = 1'000'000'000;
  std::int64_t period_ns = 1'000'000;
};

CycleConfig bench_config(ComplianceMode mode) {
  CycleConfig c;
  c.period_s = 0.001;  // 1 kHz
  c.compliance = mode;
  c.sync_every_ticks = 1;
  c.max_compliance_age_s = 1e6;
  c.safety.max_displacement_m = 0.02;
  c.control.stall_window_s = 1e6;
  c.control.approach_speed_m_s = 1.0;
  c.safety.max_gripper_speed_m_s = 0.01;
  return c;
}

void timed_ticks(benchmark::State& state, Rig& rig) {
  std::vector<double> us;
  us.reserve(1 << 20);
  const std::uint64_t swaps0 = rig.cycle.counters().compliance_swaps;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    rig.tick();
    const auto t1 = std::chrono::steady_clock::now();
    if (us.size() < us.capacity()) us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
  }
  if (rig.cycle.mode() != messages::Mode::kManipulating) state.SkipWithError("left manipulating mode");
  std::sort(us.begin(), us.end());
  const auto pct = [&](double p) {
    return us.empty() ? 0.0 : us[static_cast<std::size_t>(p * (us.size() - 1))];
  };
  state.counters["p50_us"] = pct(0.50);
  state.counters["p99_us"] = pct(0.99);
  state.counters["max_us"] = us.empty() ? 0.0 : us.back();
  state.counters["swaps_per_1k"] = 1000.0 *
                                   static_cast<double>(rig.cycle.counters().compliance_swaps - swaps0) /
                                   static_cast<double>(us.size());
}

void BM_StepSyncEveryTick(benchmark::State& state) {
  Rig rig(bench_config(ComplianceMode::kSynchronous));
  timed_ticks(state, rig);
}
BENCHMARK(BM_StepSyncEveryTick)->Unit(benchmark::kMicrosecond);

void BM_StepAsync(benchmark::State& state) {
  Rig rig(bench_config(ComplianceMode::kAsynchronous));
  ComplianceUpdater updater(rig.cycle.compliance_link());
  updater.start();
  timed_ticks(state, rig);
  updater.stop();
  state.counters["snapshots"] = static_cast<double>(updater.published());
}
BENCHMARK(BM_StepAsync)->Unit(benchmark::kMicrosecond);

void BM_StepAsyncPaced(benchmark::State& state) {
  // As Async, but ticks paced at 1 kHz (sleep to the next ms), as the loop
  // runs: the updater gets the other core's time between ticks.
  Rig rig(bench_config(ComplianceMode::kAsynchronous));
  ComplianceUpdater updater(rig.cycle.compliance_link());
  updater.start();
  std::vector<double> us;
  us.reserve(1 << 16);
  auto next = std::chrono::steady_clock::now();
  for (auto _ : state) {
    next += std::chrono::milliseconds(1);
    std::this_thread::sleep_until(next);
    const auto t0 = std::chrono::steady_clock::now();
    rig.tick();
    const auto t1 = std::chrono::steady_clock::now();
    if (us.size() < us.capacity()) us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
  }
  updater.stop();
  std::sort(us.begin(), us.end());
  const auto pct = [&](double p) {
    return us.empty() ? 0.0 : us[static_cast<std::size_t>(p * (us.size() - 1))];
  };
  state.counters["p50_us"] = pct(0.50);
  state.counters["p99_us"] = pct(0.99);
  state.counters["max_us"] = us.empty() ? 0.0 : us.back();
  state.counters["snapshots"] = static_cast<double>(updater.published());
  state.counters["last_age_ms"] = 1e3 * rig.out->state.compliance_age_s;
}
BENCHMARK(BM_StepAsyncPaced)->Unit(benchmark::kMicrosecond)->Iterations(3000)->UseRealTime();

void BM_UpdaterWork(benchmark::State& state) {
  Rig rig(bench_config(ComplianceMode::kAsynchronous));
  ComplianceLink link = rig.cycle.compliance_link();
  ComplianceEngine engine(*link.model, link.features, link.grasps);
  ComplianceSnapshot snap;
  engine.size(snap);
  ModelConfiguration config;
  engine.size(config);
  config.positions = rig.cycle.model_positions();
  for (auto _ : state) {
    const fem::StepStatus s = engine.compute(config, snap);
    if (s != fem::StepStatus::kOk) state.SkipWithError("compute failed");
  }
}
BENCHMARK(BM_UpdaterWork)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace softgrasp::loop
