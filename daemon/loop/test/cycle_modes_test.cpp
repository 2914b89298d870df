// Every mode transition of ControlCycle driven by fake-clock inputs: the
// nominal path, each command in the modes where it applies (table-driven),
// the approach outcomes, converged and stalled, and refused commands.

#include <gtest/gtest.h>

#include "loop_test_support.hpp"
#include "softgrasp/core/error.hpp"

namespace softgrasp::loop {
namespace {

using messages::CommandKind;
using messages::Mode;
using test::FakeCell;

TEST(CycleModes, NominalPathEmitsEveryTransitionWithItsReason) {
  FakeCell cell;
  cell.tick();
  EXPECT_EQ(cell.cycle.mode(), Mode::kIdle);
  ASSERT_EQ(cell.out->command_count, 1u);
  EXPECT_EQ(cell.out->commands[0].mode, ipc::CommandMode::kHold);  // idle: hold every tick
  cell.to_manipulating();
  // The arm was commanded towards the grasp point at bounded speed, then closed.
  EXPECT_NEAR((FakeCell::to_eig(cell.arm.gripper_position_m) - cell.cycle.grasp_point_cell(0)).norm(), 0.0,
              1e-9);
  EXPECT_TRUE(cell.saw("goal 1 and plan 2 ready"));
  EXPECT_TRUE(cell.saw("operator start"));
  EXPECT_TRUE(cell.saw("grasp confirmed"));
  // World jumps to the target: the next frame converges.
  for (int i = 0; i < cell.cycle.num_features(); ++i) {
    const fem::Index node = cell.scene.feature_nodes[static_cast<std::size_t>(i)];
    cell.world.col(node) = cell.scene.mesh.nodes.col(node) + Eigen::Vector3d(0.0, 0.0, 0.005);
  }
  ASSERT_TRUE(cell.run_until(Mode::kConverged, 3));
  EXPECT_TRUE(cell.saw("converged: RMS feature error 0.000 mm"));
  EXPECT_EQ(cell.out->commands[0].mode, ipc::CommandMode::kHold);
  const messages::ModeTransition& t = cell.transitions.back();
  EXPECT_EQ(t.from, Mode::kManipulating);
  EXPECT_EQ(t.to, Mode::kConverged);
  EXPECT_EQ(cell.out->state.mode, Mode::kConverged);
}

// A goal is told once: "accepted" when it comes alone, and not again when
// it comes back with its plan (softgraspd's planned cycle), which says
// "goal N and plan M ready".
TEST(CycleModes, AGoalIsToldOnceAloneAndNotAgainWithItsPlan) {
  const auto count = [](const FakeCell& c, const std::string& needle) {
    int n = 0;
    for (const auto& t : c.transitions) n += std::string(view(t.reason)).find(needle) != std::string::npos;
    return n;
  };
  FakeCell alone;
  alone.send_goal({0, 0, 0.005});
  alone.tick();
  EXPECT_EQ(count(alone, "goal 1 accepted (" + std::to_string(alone.cycle.num_features()) + " features)"), 1);
  FakeCell with_plan;
  with_plan.send_goal({0, 0, 0.005});
  with_plan.send_plan();
  with_plan.tick();
  ASSERT_EQ(with_plan.cycle.mode(), Mode::kPlanned);
  EXPECT_EQ(count(with_plan, "accepted"), 0);
  EXPECT_EQ(count(with_plan, "goal 1 and plan 2 ready"), 1);
}

// The state shows a grasp only while a plan is in force: not in idle
// before any plan (the cycle's placeholder grasp), and not after a reset.
TEST(CycleModes, StateShowsAGraspOnlyWithAPlanInForce) {
  FakeCell cell;
  cell.tick();
  ASSERT_EQ(cell.cycle.mode(), Mode::kIdle);
  EXPECT_EQ(cell.out->state.grasp_nodes[0], messages::kNoGraspNode);
  cell.send_goal({0, 0, 0.005});
  cell.tick();
  EXPECT_EQ(cell.out->state.grasp_nodes[0], messages::kNoGraspNode) << "a goal alone is no plan";
  cell.send_plan();
  cell.tick();
  ASSERT_EQ(cell.cycle.mode(), Mode::kPlanned);
  EXPECT_EQ(cell.out->state.grasp_nodes[0], cell.cycle.grasp_ids()[0]);
  cell.send(CommandKind::kReset);
  cell.tick();
  ASSERT_EQ(cell.cycle.mode(), Mode::kIdle);
  EXPECT_EQ(cell.out->state.grasp_nodes[0], messages::kNoGraspNode);
}

TEST(CycleModes, ApproachMovesAtBoundedSpeedWithOpenJaws) {
  FakeCell cell;
  cell.send_goal({0, 0, 0.005});
  cell.send_plan();
  cell.tick();
  cell.send(CommandKind::kStart);
  Eigen::Vector3d last = FakeCell::to_eig(cell.arm.gripper_position_m);
  cell.tick();
  ASSERT_EQ(cell.cycle.mode(), Mode::kApproaching);
  const double max_step = cell.cycle.config().control.approach_speed_m_s * cell.cycle.config().period_s;
  int moving = 0;
  while (cell.cycle.mode() == Mode::kApproaching && moving < 1000) {
    const Eigen::Vector3d p = FakeCell::to_eig(cell.out->commands[0].position_m);
    EXPECT_LE((p - last).norm(), max_step * (1 + 1e-9));
    if (cell.out->commands[0].gripper == ipc::GripperAction::kOpen) ++moving;
    last = p;
    cell.tick();
  }
  EXPECT_GE(moving, 10);  // 4 mm at 0.1 mm per tick, jaws open
  EXPECT_EQ(cell.cycle.mode(), Mode::kManipulating);
}

TEST(CycleModes, MissedGraspFaults) {
  FakeCell cell;
  cell.close_result = ipc::GraspState::kClosedEmpty;
  cell.send_goal({0, 0, 0.005});
  cell.send_plan();
  cell.tick();
  cell.send(CommandKind::kStart);
  ASSERT_TRUE(cell.run_until(Mode::kFault, 2000));
  EXPECT_TRUE(cell.saw("missed grasp")) << cell.last_reason();
  EXPECT_EQ(cell.transitions.back().from, Mode::kApproaching);
  cell.tick();
  EXPECT_EQ(cell.out->commands[0].mode, ipc::CommandMode::kHold);
}

TEST(CycleModes, GraspTimeoutFaults) {
  FakeCell cell;
  cell.close_result = ipc::GraspState::kClosing;  // never confirms
  cell.send_goal({0, 0, 0.005});
  cell.send_plan();
  cell.tick();
  cell.send(CommandKind::kStart);
  ASSERT_TRUE(cell.run_until(Mode::kFault, 5000));
  EXPECT_TRUE(cell.saw("grasp not confirmed")) << cell.last_reason();
}

TEST(CycleModes, StallsWhenTheErrorStopsDecreasing) {
  CycleConfig config = test::quick_config();
  config.control.stall_window_s = 0.1;
  FakeCell cell(config);
  cell.to_manipulating();
  // The world does not follow the gripper: the measured error never improves.
  ASSERT_TRUE(cell.run_until(Mode::kStalled, 200)) << cell.last_reason();
  EXPECT_TRUE(cell.saw("stalled: best RMS feature error 5.000 mm improved by 0.00 %")) << cell.last_reason();
  cell.tick();
  EXPECT_EQ(cell.out->commands[0].mode, ipc::CommandMode::kHold);
}

// Commands: from a mode reached by a setup path, the command leads to the
// expected mode (or is refused and the mode stays).
struct CommandCase {
  const char* name;
  Mode from;
  CommandKind kind;
  Mode to;
  bool accepted;
};

void reach(FakeCell& cell, Mode m) {
  switch (m) {
    case Mode::kIdle:
      cell.tick();
      return;
    case Mode::kPlanned:
      cell.send_goal({0, 0, 0.005});
      cell.send_plan();
      cell.tick();
      return;
    case Mode::kApproaching:
      reach(cell, Mode::kPlanned);
      cell.send(CommandKind::kStart);
      cell.tick();
      return;
    case Mode::kManipulating:
      cell.to_manipulating();
      return;
    case Mode::kPaused:
      cell.to_manipulating();
      cell.send(CommandKind::kPause);
      cell.tick();
      return;
    case Mode::kConverged:
      cell.to_manipulating(Eigen::Vector3d::Zero());  // the world is at the target
      cell.tick();
      return;
    case Mode::kStalled:
    case Mode::kFault:
      cell.to_manipulating();
      cell.overruns = 1000;
      cell.tick();
      cell.overruns = 0;
      return;
  }
}

class CycleCommands : public ::testing::TestWithParam<CommandCase> {};

TEST_P(CycleCommands, LeadsToTheDocumentedMode) {
  const CommandCase& c = GetParam();
  FakeCell cell;
  reach(cell, c.from);
  ASSERT_EQ(cell.cycle.mode(), c.from) << cell.last_reason();
  const std::size_t replies = cell.replies.size();
  cell.send(c.kind);
  cell.tick();
  EXPECT_EQ(cell.cycle.mode(), c.to) << cell.last_reason();
  ASSERT_EQ(cell.replies.size(), replies + 1);
  EXPECT_EQ(cell.replies.back().accepted, c.accepted) << view(cell.replies.back().reason);
  EXPECT_EQ(cell.replies.back().request_id, cell.command.request_id);
  EXPECT_FALSE(view(cell.replies.back().reason).empty());
  if (c.accepted && c.from != c.to) {
    EXPECT_EQ(cell.transitions.back().from, c.from);
    EXPECT_EQ(cell.transitions.back().to, c.to);
  }
  if (c.kind == CommandKind::kAbort && c.accepted) {
    EXPECT_EQ(cell.out->commands[0].mode, ipc::CommandMode::kQuickStop);
  }
}

INSTANTIATE_TEST_SUITE_P(
    Cycle, CycleCommands,
    ::testing::Values(
        CommandCase{"PlanInPlanned", Mode::kPlanned, CommandKind::kPlan, Mode::kPlanned, true},
        CommandCase{"PlanInIdleWithoutGoal", Mode::kIdle, CommandKind::kPlan, Mode::kIdle, false},
        CommandCase{"StartInIdle", Mode::kIdle, CommandKind::kStart, Mode::kIdle, false},
        CommandCase{"StartInPlanned", Mode::kPlanned, CommandKind::kStart, Mode::kApproaching, true},
        CommandCase{"PauseApproaching", Mode::kApproaching, CommandKind::kPause, Mode::kPaused, true},
        CommandCase{"PauseManipulating", Mode::kManipulating, CommandKind::kPause, Mode::kPaused, true},
        CommandCase{"PauseInIdle", Mode::kIdle, CommandKind::kPause, Mode::kIdle, false},
        CommandCase{"ResumeFromPaused", Mode::kPaused, CommandKind::kResume, Mode::kManipulating, true},
        CommandCase{"ResumeInManipulating", Mode::kManipulating, CommandKind::kResume, Mode::kManipulating,
                    false},
        CommandCase{"StopManipulating", Mode::kManipulating, CommandKind::kStop, Mode::kIdle, true},
        CommandCase{"StopPaused", Mode::kPaused, CommandKind::kStop, Mode::kIdle, true},
        CommandCase{"StopConverged", Mode::kConverged, CommandKind::kStop, Mode::kIdle, true},
        CommandCase{"StopInFault", Mode::kFault, CommandKind::kStop, Mode::kFault, false},
        CommandCase{"ResetFault", Mode::kFault, CommandKind::kReset, Mode::kIdle, true},
        CommandCase{"ResetConverged", Mode::kConverged, CommandKind::kReset, Mode::kIdle, true},
        CommandCase{"ResetManipulating", Mode::kManipulating, CommandKind::kReset, Mode::kManipulating,
                    false},
        CommandCase{"AbortManipulating", Mode::kManipulating, CommandKind::kAbort, Mode::kFault, true},
        CommandCase{"AbortApproaching", Mode::kApproaching, CommandKind::kAbort, Mode::kFault, true},
        CommandCase{"AbortInFault", Mode::kFault, CommandKind::kAbort, Mode::kFault, false}),
    [](const ::testing::TestParamInfo<CommandCase>& i) { return std::string(i.param.name); });

TEST(CycleModes, PauseHoldsAndResumeContinuesTheTask) {
  FakeCell cell;
  cell.to_manipulating();
  cell.tick();
  EXPECT_EQ(cell.out->commands[0].mode, ipc::CommandMode::kMove);
  cell.send(CommandKind::kPause);
  cell.tick();
  ASSERT_EQ(cell.cycle.mode(), Mode::kPaused);
  const ipc::Vec3 held = cell.arm.gripper_position_m;
  for (int k = 0; k < 20; ++k) {
    cell.tick();
    EXPECT_EQ(cell.out->commands[0].mode, ipc::CommandMode::kHold);
  }
  EXPECT_EQ(cell.arm.gripper_position_m.z, held.z);
  cell.send(CommandKind::kResume);
  cell.tick();
  EXPECT_EQ(cell.cycle.mode(), Mode::kManipulating);
  cell.tick();
  EXPECT_EQ(cell.out->commands[0].mode, ipc::CommandMode::kMove);
  EXPECT_GT(cell.arm.gripper_position_m.z, held.z);  // the target is 5 mm up
}

TEST(CycleModes, StartRefusedWithoutAFreshArmOrObservation) {
  FakeCell cell;
  reach(cell, Mode::kPlanned);
  cell.arm_status = InputStatus::kStale;
  cell.send(CommandKind::kStart);
  cell.tick();
  EXPECT_EQ(cell.cycle.mode(), Mode::kPlanned);
  EXPECT_NE(view(cell.replies.back().reason).find("arm 0 state stale"), std::string_view::npos)
      << view(cell.replies.back().reason);
  EXPECT_NE(cell.out->flags & flags::kArmNotReady, 0u);
  cell.arm_status = InputStatus::kFresh;
  cell.observation_status = InputStatus::kAbsent;
  cell.send(CommandKind::kStart);
  cell.tick();
  EXPECT_EQ(cell.cycle.mode(), Mode::kPlanned);
  EXPECT_NE(view(cell.replies.back().reason).find("observation absent"), std::string_view::npos);
}

TEST(CycleModes, BadGoalAndForeignPlanAreRejectedWithAReason) {
  FakeCell cell;
  cell.send_goal({0, 0, 0.005}, 3);
  cell.tick();
  EXPECT_TRUE(cell.saw("rejected: 3 key points"));
  cell.send_plan(999999);
  cell.tick();
  EXPECT_TRUE(cell.saw("plan 2 rejected"));
  EXPECT_EQ(cell.cycle.mode(), Mode::kIdle);
  cell.send_goal({0, 0, 0.005});
  cell.send_plan();
  cell.tick();
  EXPECT_EQ(cell.cycle.mode(), Mode::kPlanned);
}

TEST(CycleModes, ACommandIsActedOnOnce) {
  FakeCell cell;
  reach(cell, Mode::kPlanned);
  cell.send(CommandKind::kPlan);
  cell.tick();
  EXPECT_NE(cell.out->flags & flags::kPlanRequested, 0u);
  const std::size_t n = cell.replies.size();
  cell.tick();  // same sequence: no second reply, no second request
  EXPECT_EQ(cell.replies.size(), n);
  EXPECT_EQ(cell.out->flags & flags::kPlanRequested, 0u);
}

}  // namespace
}  // namespace softgrasp::loop

namespace softgrasp::loop {
namespace {

TEST(CycleSetupErrors, NameTheFieldAndWhatWasExpected) {
  const fem::Scene& scene = test::liver();
  const auto message = [&](const CycleSetup& s, const CycleConfig& c) {
    try {
      ControlCycle cycle(scene, s, c);
    } catch (const core::InputError& e) {
      return std::string(e.what());
    }
    return std::string("(no error)");
  };
  const CycleConfig ok = test::quick_config();
  EXPECT_NE(message(CycleSetup{{scene.fixed_nodes[0]}, {}}, ok).find("grasp_nodes: node tag"),
            std::string::npos);
  EXPECT_NE(
      message(CycleSetup{{scene.candidate_nodes[0], scene.candidate_nodes[1], scene.candidate_nodes[2]}, {}},
              ok)
          .find("expected 1 or 2 grasp nodes"),
      std::string::npos);
  CycleConfig bad = ok;
  bad.safety.max_grasp_force_n = 0.0;
  EXPECT_NE(message(CycleSetup{{scene.candidate_nodes[0]}, {}}, bad).find("safety.max_grasp_force_n"),
            std::string::npos);
  bad = ok;
  bad.safety.workspace_min_m[1] = 2.0;
  EXPECT_NE(message(CycleSetup{{scene.candidate_nodes[0]}, {}}, bad).find("safety.workspace"),
            std::string::npos);
}

}  // namespace
}  // namespace softgrasp::loop
