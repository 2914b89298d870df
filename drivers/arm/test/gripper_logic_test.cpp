#include "softgrasp/arm/gripper_logic.hpp"

#include <gtest/gtest.h>

#include <algorithm>

#include "softgrasp/test_support/alloc_counter.hpp"

namespace softgrasp::arm {
namespace {

constexpr double kDt = 0.001;
constexpr std::int64_t kDtNs = 1'000'000;

GripperSettings settings() {
  GripperSettings s;
  s.open_m = 0.02;
  s.closed_m = 0.0;
  s.speed_m_s = 0.05;
  s.grasp_detection_m = 0.001;
  s.blocked_following_error_m = 0.002;
  s.jam_timeout_s = 0.2;
  return s;
}

/// Jaws that follow the target one cycle late, stopped by an object of `width` (0: none) or stuck.
struct Jaws {
  double opening = 0.02;
  double width = 0.0;
  bool stuck = false;
  void follow(double target) {
    if (stuck) return;
    opening = std::max(target, width);
  }
};

/// Runs until the state settles or `cycles` pass; returns the last step.
GripperStep run(GripperLogic& logic, Jaws& jaws, std::int64_t& now, int cycles) {
  GripperStep step;
  for (int i = 0; i < cycles; ++i) {
    step = logic.step(jaws.opening, kDt, now);
    jaws.follow(step.target_m);
    now += kDtNs;
  }
  return step;
}

TEST(GripperLogic, ClosingOnTissueIsAGraspShortOfClosed) {
  GripperLogic logic(settings());
  Jaws jaws{.opening = 0.02, .width = 0.004};
  logic.reset(jaws.opening);
  EXPECT_EQ(logic.state(), ipc::GraspState::kOpen);
  std::int64_t now = 0;
  logic.request(ipc::GripperAction::kClose, now);
  EXPECT_EQ(logic.state(), ipc::GraspState::kClosing);
  const GripperStep step = run(logic, jaws, now, 1000);
  EXPECT_EQ(step.grasp_state, ipc::GraspState::kGrasped);
  EXPECT_FALSE(step.jammed);
  // The squeeze is the blocked following error, not more.
  EXPECT_NEAR(step.target_m, 0.004 - 0.002, 1e-12);
}

TEST(GripperLogic, ClosingOnNothingIsClosedEmpty) {
  GripperLogic logic(settings());
  Jaws jaws{.opening = 0.02};
  logic.reset(jaws.opening);
  std::int64_t now = 0;
  logic.request(ipc::GripperAction::kClose, now);
  const GripperStep step = run(logic, jaws, now, 1000);
  EXPECT_EQ(step.grasp_state, ipc::GraspState::kClosedEmpty);
  EXPECT_DOUBLE_EQ(step.target_m, 0.0);
}

TEST(GripperLogic, TheRampRespectsTheJawSpeed) {
  GripperLogic logic(settings());
  Jaws jaws{.opening = 0.02};
  logic.reset(jaws.opening);
  std::int64_t now = 0;
  logic.request(ipc::GripperAction::kClose, now);
  double previous = 0.02;
  for (int i = 0; i < 100; ++i) {
    const GripperStep step = run(logic, jaws, now, 1);
    EXPECT_LE(previous - step.target_m, 0.05 * kDt + 1e-15);
    previous = step.target_m;
  }
}

TEST(GripperLogic, OpeningAfterAGraspReachesOpen) {
  GripperLogic logic(settings());
  Jaws jaws{.opening = 0.02, .width = 0.004};
  logic.reset(jaws.opening);
  std::int64_t now = 0;
  logic.request(ipc::GripperAction::kClose, now);
  (void)run(logic, jaws, now, 1000);
  jaws.width = 0.0;
  logic.request(ipc::GripperAction::kOpen, now);
  EXPECT_EQ(logic.state(), ipc::GraspState::kOpening);
  const GripperStep step = run(logic, jaws, now, 1000);
  EXPECT_EQ(step.grasp_state, ipc::GraspState::kOpen);
  EXPECT_DOUBLE_EQ(step.target_m, 0.02);
}

TEST(GripperLogic, JawsThatDoNotMoveAreJammed) {
  GripperLogic logic(settings());
  Jaws jaws{.opening = 0.02, .stuck = true};
  logic.reset(jaws.opening);
  std::int64_t now = 0;
  logic.request(ipc::GripperAction::kClose, now);
  GripperStep step = run(logic, jaws, now, 150);
  EXPECT_FALSE(step.jammed);
  step = run(logic, jaws, now, 100);
  EXPECT_TRUE(step.jammed);
  // Not called a grasp: the jaws never moved.
  EXPECT_EQ(step.grasp_state, ipc::GraspState::kClosing);
  EXPECT_DOUBLE_EQ(step.target_m, 0.02);
}

TEST(GripperLogic, ARepeatedCloseDoesNotRestartTheGrasp) {
  GripperLogic logic(settings());
  Jaws jaws{.opening = 0.02, .width = 0.004};
  logic.reset(jaws.opening);
  std::int64_t now = 0;
  logic.request(ipc::GripperAction::kClose, now);
  (void)run(logic, jaws, now, 1000);
  logic.request(ipc::GripperAction::kClose, now);  // the daemon repeats its command every tick
  EXPECT_EQ(logic.state(), ipc::GraspState::kGrasped);
}

TEST(GripperLogic, StepAllocatesNothing) {
  GripperLogic logic(settings());
  Jaws jaws{.opening = 0.02, .width = 0.004};
  logic.reset(jaws.opening);
  std::int64_t now = 0;
  logic.request(ipc::GripperAction::kClose, now);
  test_support::AllocationCounter counter;
  (void)run(logic, jaws, now, 500);
  EXPECT_EQ(counter.allocations(), 0U);
}

}  // namespace
}  // namespace softgrasp::arm
