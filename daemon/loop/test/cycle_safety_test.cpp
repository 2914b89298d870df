// Each safety check of the cycle, in manipulating mode (the others where
// they apply): the per-tick step / speed bound, the displacement from the
// grasp point, the workspace box, the predicted grasp force, stale or old
// observation → hold (and back), arm fault / stale / absent / old → fault +
// hold, grasp lost → fault, persistent overruns → fault, command ring full →
// fault. Each limit also shows in the output flags (never silent).

#include <gtest/gtest.h>

#include "loop_test_support.hpp"

namespace softgrasp::loop {
namespace {

using messages::Mode;
using test::FakeCell;

// The setpoint (also valid on hold ticks, whose command carries no position).
Eigen::Vector3d commanded(const FakeCell& c) { return FakeCell::to_eig(c.out->state.last_command_m[0]); }

TEST(CycleSafety, StepAndSpeedBoundPerTick) {
  CycleConfig config = test::quick_config();
  config.safety.max_gripper_speed_m_s = 0.01;  // 20 µm per 2 ms tick
  FakeCell cell(config);
  cell.to_manipulating({0.0, 0.0, 0.02});  // far target: the bound is active
  Eigen::Vector3d last = commanded(cell);
  int limited = 0;
  for (int k = 0; k < 50; ++k) {
    cell.tick();
    ASSERT_EQ(cell.out->commands[0].mode, ipc::CommandMode::kMove);
    const Eigen::Vector3d p = commanded(cell);
    EXPECT_LE((p - last).norm(), 0.01 * 0.002 * (1 + 1e-9));
    limited += (cell.out->flags & flags::kStepLimited) != 0;
    last = p;
  }
  EXPECT_GT(limited, 40);
  EXPECT_GE(cell.cycle.counters().step_limited, static_cast<std::uint64_t>(limited));
  // max_step_m tighter than speed × period wins.
  CycleConfig tight = config;
  tight.safety.max_step_m = 5e-6;
  FakeCell cell2(tight);
  cell2.to_manipulating({0.0, 0.0, 0.02});
  last = commanded(cell2);
  for (int k = 0; k < 20; ++k) {
    cell2.tick();
    EXPECT_LE((commanded(cell2) - last).norm(), 5e-6 * (1 + 1e-9));
    last = commanded(cell2);
  }
}

TEST(CycleSafety, DisplacementFromTheGraspPointIsBounded) {
  CycleConfig config = test::quick_config();
  config.safety.max_displacement_m = 0.002;
  FakeCell cell(config);
  cell.to_manipulating({0.003, 0.0, 0.01});
  const Eigen::Vector3d grasp = commanded(cell);
  bool limited = false;
  for (int k = 0; k < 300; ++k) {
    cell.tick();
    if (cell.cycle.mode() != Mode::kManipulating) break;
    EXPECT_LE((commanded(cell) - grasp).norm(), 0.002 * (1 + 1e-9));
    limited = limited || (cell.out->flags & flags::kDisplacementLimited) != 0;
  }
  EXPECT_TRUE(limited);
  EXPECT_NEAR((commanded(cell) - grasp).norm(), 0.002, 1e-6);  // it went to the bound, not beyond
}

TEST(CycleSafety, WorkspaceBoxIsNeverLeft) {
  CycleConfig config = test::quick_config();
  FakeCell probe;
  const Eigen::Vector3d g = probe.cycle.grasp_point_cell(0);
  config.safety.workspace_max_m[2] = g.z() + 0.001;  // 1 mm above the grasp point
  FakeCell cell(config);
  cell.arm.gripper_position_m = FakeCell::to_vec(g + Eigen::Vector3d(0, 0, 0.0005));
  cell.to_manipulating({0.0, 0.0, 0.01});
  bool limited = false;
  for (int k = 0; k < 200; ++k) {
    cell.tick();
    EXPECT_LE(commanded(cell).z(), g.z() + 0.001 + 1e-12);
    limited = limited || (cell.out->flags & flags::kWorkspaceLimited) != 0;
  }
  EXPECT_TRUE(limited);
  EXPECT_NEAR(commanded(cell).z(), g.z() + 0.001, 1e-9);
}

TEST(CycleSafety, GripperOutsideTheWorkspaceFaults) {
  FakeCell cell;
  cell.to_manipulating();
  cell.arm_follows = false;
  cell.arm.gripper_position_m.x = 5.0;  // the arm is somewhere it must not be
  cell.tick();
  EXPECT_EQ(cell.cycle.mode(), Mode::kFault);
  EXPECT_TRUE(cell.saw("outside the workspace box"));
}

TEST(CycleSafety, PredictedGraspForceIsBounded) {
  CycleConfig config = test::quick_config();
  config.safety.max_grasp_force_n = 0.2;  // N; a 1 cm lift needs ~1.5 N
  FakeCell cell(config);
  cell.to_manipulating({0.0, 0.0, 0.01});
  bool limited = false;
  for (int k = 0; k < 400; ++k) {
    cell.tick();
    if (cell.cycle.mode() != Mode::kManipulating) break;
    EXPECT_LE(cell.cycle.predicted_grasp_force(0).norm(), 0.2 * (1 + 1e-9));
    limited = limited || (cell.out->flags & flags::kForceLimited) != 0;
  }
  EXPECT_TRUE(limited);
  EXPECT_GT(cell.cycle.counters().force_limited, 0u);
  EXPECT_NEAR(cell.cycle.predicted_grasp_force(0).norm(), 0.2, 1e-3);
}

TEST(CycleSafety, StaleObservationHoldsAndResumes) {
  FakeCell cell;
  cell.to_manipulating();
  cell.tick();
  ASSERT_EQ(cell.out->commands[0].mode, ipc::CommandMode::kMove);
  // Camera stops: frames age past the timeout (0.1 s = 50 ticks).
  cell.camera_live = false;
  int held = 0;
  for (int k = 0; k < 80; ++k) {
    cell.tick();
    if (cell.out->commands[0].mode == ipc::CommandMode::kHold) {
      ++held;
      EXPECT_NE(cell.out->flags & flags::kHoldObservation, 0u);
    }
  }
  EXPECT_GE(held, 25);
  EXPECT_EQ(cell.cycle.mode(), Mode::kManipulating);  // documented: hold, mode stays
  EXPECT_TRUE(cell.saw("hold: observation fresh (age 10")) << cell.last_reason();
  // Channel says stale: hold at once, even with a young value.
  cell.camera_live = true;
  cell.tick();
  EXPECT_TRUE(cell.saw("resume: observation fresh"));
  EXPECT_EQ(cell.out->commands[0].mode, ipc::CommandMode::kMove);
  cell.observation_status = InputStatus::kStale;
  cell.tick();
  EXPECT_EQ(cell.out->commands[0].mode, ipc::CommandMode::kHold);
  EXPECT_TRUE(cell.saw("hold: observation stale"));
  cell.observation_status = InputStatus::kAbsent;
  cell.tick();
  EXPECT_EQ(cell.out->commands[0].mode, ipc::CommandMode::kHold);
  EXPECT_EQ(cell.cycle.mode(), Mode::kManipulating);
}

TEST(CycleSafety, StaleComplianceHolds) {
  CycleConfig config = test::quick_config();
  config.compliance = ComplianceMode::kAsynchronous;  // no updater runs: the snapshot ages
  config.max_compliance_age_s = 0.05;
  FakeCell cell(config);
  cell.to_manipulating();
  cell.tick();
  ASSERT_EQ(cell.cycle.mode(), Mode::kManipulating);
  bool held = false;
  for (int k = 0; k < 60 && !held; ++k) {
    cell.tick();
    held = (cell.out->flags & flags::kHoldCompliance) != 0;
  }
  EXPECT_TRUE(held);
  EXPECT_EQ(cell.out->commands[0].mode, ipc::CommandMode::kHold);
  EXPECT_TRUE(cell.saw("hold: compliance snapshot"));
}

TEST(CycleSafety, OldButCurrentComplianceDoesNotHold) {
  // A snapshot of the configuration the model is still in is current, however
  // long the cycle waited before manipulating: no hold on the first ticks.
  CycleConfig config = test::quick_config();
  config.compliance = ComplianceMode::kAsynchronous;  // no updater runs
  config.max_compliance_age_s = 0.05;
  FakeCell cell(config);
  for (int k = 0; k < 100; ++k) cell.tick();  // 0.2 s idle, 4x the age limit
  cell.to_manipulating();
  ASSERT_EQ(cell.cycle.mode(), Mode::kManipulating);
  EXPECT_EQ(cell.out->flags & flags::kHoldCompliance, 0u);
  EXPECT_FALSE(cell.saw("hold: compliance snapshot"));
}

struct ArmFaultCase {
  const char* name;
  void (*inject)(FakeCell&);
  const char* reason;
};

class CycleArmFaults : public ::testing::TestWithParam<ArmFaultCase> {};

TEST_P(CycleArmFaults, FaultAndHold) {
  FakeCell cell;
  cell.to_manipulating();
  cell.tick();
  GetParam().inject(cell);
  cell.tick();
  EXPECT_EQ(cell.cycle.mode(), Mode::kFault) << cell.last_reason();
  EXPECT_TRUE(cell.saw(GetParam().reason)) << cell.last_reason();
  EXPECT_EQ(cell.out->commands[0].mode, ipc::CommandMode::kHold);
  cell.tick();
  EXPECT_EQ(cell.out->commands[0].mode, ipc::CommandMode::kHold);
}

INSTANTIATE_TEST_SUITE_P(
    Cycle, CycleArmFaults,
    ::testing::Values(
        ArmFaultCase{"FaultBits", [](FakeCell& c) { c.arm.fault_bits = ipc::ArmFault::kOverForce; },
                     "arm 0 reports a fault (fault bits 0x20)"},
        ArmFaultCase{"DriverFault", [](FakeCell& c) { c.arm.driver_state = ipc::DriverState::kFault; },
                     "arm 0 reports a fault"},
        ArmFaultCase{"Stale", [](FakeCell& c) { c.arm_status = InputStatus::kStale; }, "arm 0 state stale"},
        ArmFaultCase{"Absent", [](FakeCell& c) { c.have_arm = false; }, "arm 0 state absent"},
        ArmFaultCase{"Old",
                     [](FakeCell& c) {
                       c.arm_live = false;
                       c.arm.time_ns = c.now_ns - 100'000'000;
                     },
                     "arm 0 state too old"},
        ArmFaultCase{"GraspLost", [](FakeCell& c) { c.arm.grasp_state = ipc::GraspState::kOpen; },
                     "grasp lost: arm 0 reports open"},
        ArmFaultCase{"Overruns", [](FakeCell& c) { c.overruns = 11; },
                     "persistent overruns: 11 in a row > 10"},
        ArmFaultCase{"CommandRingFull", [](FakeCell& c) { c.command_drops = 1; },
                     "gripper command ring full"}),
    [](const ::testing::TestParamInfo<ArmFaultCase>& i) { return std::string(i.param.name); });

TEST(CycleSafety, OverrunsBelowTheLimitDoNotFault) {
  FakeCell cell;
  cell.to_manipulating();
  cell.overruns = 10;
  for (int k = 0; k < 5; ++k) cell.tick();
  EXPECT_EQ(cell.cycle.mode(), Mode::kManipulating);
  cell.overruns = 11;
  cell.tick();
  EXPECT_EQ(cell.cycle.mode(), Mode::kFault);
}

TEST(CycleSafety, ArmProblemsWhileIdleAreFlaggedNotFaulted) {
  FakeCell cell;
  cell.arm.fault_bits = ipc::ArmFault::kEmergencyStop;
  cell.tick();
  EXPECT_EQ(cell.cycle.mode(), Mode::kIdle);
  EXPECT_NE(cell.out->flags & flags::kArmNotReady, 0u);
}

}  // namespace
}  // namespace softgrasp::loop
