// The cycle closing the loop in-process against a sim::TissueWorld
// (Neo-Hookean ground truth; the controller's model is the scene's
// corotational law) on the shipped liver, with a fake clock: a camera frame
// every 3 ticks shows the world's feature nodes, the arm follows the
// commanded position exactly and the world re-solves with the grasp node at
// the arm. The target is the paper's §5.2 kind: a forward FEM solve under a
// force on the grasp candidate. Reaches converged with the RMS feature error
// below tolerance; a camera outage mid-run holds; an arm fault faults.

#include "softgrasp/sim/closed_loop.hpp"

#include <gtest/gtest.h>

#include <cstdio>

#include "loop_test_support.hpp"
#include "softgrasp/loop/compliance_updater.hpp"
#include "softgrasp/sim/synthetic_target.hpp"

namespace softgrasp::loop {
namespace {

using messages::Mode;
using test::FakeCell;

struct WorldCell {
  explicit WorldCell(const CycleConfig& config) : cell(config) {
    const fem::Scene& scene = cell.scene;
    const fem::Index grasp = cell.cycle.grasp_nodes()[0];
    const std::vector<fem::NodalForce> forces{{grasp, Eigen::Vector3d(0.3, -0.2, 1.5)}};
    target = sim::make_synthetic_target(scene, forces, scene.material);
    fem::MaterialParams law = scene.material;
    law.model = fem::MaterialModel::kNeoHookean;
    const std::vector<fem::Index> grasps{grasp};
    world = std::make_unique<sim::TissueWorld>(scene.mesh, law, scene.fixed_nodes, grasps);
    std::vector<Eigen::Vector3d> goal;
    for (const auto& f : target.target.features) goal.push_back(f.target);
    cell.send_targets(goal);
    cell.send_plan();
  }

  /// One tick; every `camera_every` ticks the world moves to the arm and is observed.
  void tick() {
    cell.tick();
    if (++ticks % camera_every != 0) {
      cell.camera_live = false;
      return;
    }
    cell.camera_live = camera_on;
    if (cell.cycle.mode() == Mode::kManipulating || cell.cycle.mode() == Mode::kPaused) {
      const Eigen::Vector3d want = FakeCell::to_eig(cell.arm.gripper_position_m) - grasp_at_close;
      const Eigen::VectorXd delta = want - world->grasp_displacement();
      if (delta.norm() > 0.0) {
        const fem::StaticReport r = world->move_grasps(delta);
        ASSERT_TRUE(r.converged()) << r.message;
      }
    }
    cell.world = world->positions();
  }

  double true_rms() const {
    double sum = 0.0;
    for (const auto& f : target.target.features)
      sum += (world->positions().col(f.node) - f.target).squaredNorm();
    return std::sqrt(sum / static_cast<double>(target.target.features.size()));
  }

  void start() {
    cell.tick();
    ASSERT_EQ(cell.cycle.mode(), Mode::kPlanned) << cell.last_reason();
    cell.send(messages::CommandKind::kStart);
    ASSERT_TRUE(cell.run_until(Mode::kManipulating, 2000)) << cell.last_reason();
    grasp_at_close = FakeCell::to_eig(cell.arm.gripper_position_m);
    initial_rms = true_rms();
  }

  FakeCell cell;
  sim::SyntheticTarget target;
  std::unique_ptr<sim::TissueWorld> world;
  Eigen::Vector3d grasp_at_close = Eigen::Vector3d::Zero();
  int ticks = 0;
  int camera_every = 3;
  bool camera_on = true;
  double initial_rms = 0.0;
};

CycleConfig closed_loop_config() {
  CycleConfig c;
  c.period_s = 0.01;  // 100 Hz: a frame every 30 ms
  c.compliance = ComplianceMode::kSynchronous;
  c.sync_every_ticks = 1;
  c.safety.max_gripper_speed_m_s = 0.02;  // 0.2 mm per tick
  c.control.convergence_tolerance_m = 3e-4;
  c.control.approach_speed_m_s = 0.05;
  return c;
}

TEST(CycleClosedLoop, ConvergesOnTheLiverAgainstANeoHookeanWorld) {
  WorldCell w(closed_loop_config());
  ASSERT_NO_FATAL_FAILURE(w.start());
  EXPECT_GT(w.initial_rms, 1e-3);
  for (int k = 0; k < 1500 && w.cell.cycle.mode() == Mode::kManipulating; ++k)
    ASSERT_NO_FATAL_FAILURE(w.tick());
  ASSERT_EQ(w.cell.cycle.mode(), Mode::kConverged) << w.cell.last_reason();
  std::printf("[ closed loop ] %d ticks of 10 ms; true RMS feature error %.3f mm -> %.3f mm; %s\n", w.ticks,
              1e3 * w.initial_rms, 1e3 * w.true_rms(), w.cell.last_reason().c_str());
  EXPECT_LE(w.cell.cycle.measured_rms_error(), 3e-4);
  EXPECT_LE(w.true_rms(), 3e-4);
  EXPECT_LT(w.true_rms(), 0.1 * w.initial_rms);
  EXPECT_TRUE(w.cell.saw("converged: RMS feature error"));
  // The loop moved at bounded speed: the step bound was active on the way.
  EXPECT_GT(w.cell.cycle.counters().step_limited, 10u);
}

TEST(CycleClosedLoop, AsynchronousSnapshotsConvergeToo) {
  CycleConfig config = closed_loop_config();
  config.compliance = ComplianceMode::kAsynchronous;
  WorldCell w(config);
  ComplianceUpdater updater(w.cell.cycle.compliance_link());
  ASSERT_NO_FATAL_FAILURE(w.start());
  for (int k = 0; k < 1500 && w.cell.cycle.mode() == Mode::kManipulating; ++k) {
    ASSERT_NO_FATAL_FAILURE(w.tick());
    if (k % 4 == 0) (void)updater.run_once();  // a snapshot every 4 ticks (40 ms old at most)
  }
  ASSERT_EQ(w.cell.cycle.mode(), Mode::kConverged) << w.cell.last_reason();
  EXPECT_LE(w.true_rms(), 3e-4);
  EXPECT_GT(w.cell.cycle.counters().compliance_swaps, 5u);
}

TEST(CycleClosedLoop, CameraOutageMidRunHoldsThenConverges) {
  WorldCell w(closed_loop_config());
  ASSERT_NO_FATAL_FAILURE(w.start());
  for (int k = 0; k < 20; ++k) ASSERT_NO_FATAL_FAILURE(w.tick());
  ASSERT_EQ(w.cell.cycle.mode(), Mode::kManipulating);
  w.camera_on = false;
  const std::uint64_t holds = w.cell.cycle.counters().hold_observation;
  Eigen::Vector3d held = Eigen::Vector3d::Zero();
  for (int k = 0; k < 40; ++k) {
    ASSERT_NO_FATAL_FAILURE(w.tick());
    if (w.cell.out->commands[0].mode == ipc::CommandMode::kHold) {
      if (held.isZero()) held = FakeCell::to_eig(w.cell.arm.gripper_position_m);
      EXPECT_EQ(FakeCell::to_eig(w.cell.arm.gripper_position_m), held);  // no motion while holding
    }
  }
  EXPECT_GT(w.cell.cycle.counters().hold_observation - holds, 20u);
  EXPECT_EQ(w.cell.cycle.mode(), Mode::kManipulating);
  EXPECT_TRUE(w.cell.saw("hold: observation"));
  w.camera_on = true;
  for (int k = 0; k < 1500 && w.cell.cycle.mode() == Mode::kManipulating; ++k)
    ASSERT_NO_FATAL_FAILURE(w.tick());
  EXPECT_TRUE(w.cell.saw("resume: observation fresh"));
  ASSERT_EQ(w.cell.cycle.mode(), Mode::kConverged) << w.cell.last_reason();
}

TEST(CycleClosedLoop, ArmFaultMidRunFaultsAndHolds) {
  WorldCell w(closed_loop_config());
  ASSERT_NO_FATAL_FAILURE(w.start());
  for (int k = 0; k < 20; ++k) ASSERT_NO_FATAL_FAILURE(w.tick());
  w.cell.arm.fault_bits = ipc::ArmFault::kTrackingError;
  ASSERT_NO_FATAL_FAILURE(w.tick());
  EXPECT_EQ(w.cell.cycle.mode(), Mode::kFault);
  EXPECT_TRUE(w.cell.saw("arm 0 reports a fault (fault bits 0x100)")) << w.cell.last_reason();
  for (int k = 0; k < 5; ++k) {
    ASSERT_NO_FATAL_FAILURE(w.tick());
    EXPECT_EQ(w.cell.out->commands[0].mode, ipc::CommandMode::kHold);
  }
}

}  // namespace
}  // namespace softgrasp::loop
