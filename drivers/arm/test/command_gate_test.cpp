#include "softgrasp/arm/command_gate.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "softgrasp/test_support/alloc_counter.hpp"

namespace softgrasp::arm {
namespace {

constexpr std::int64_t kMs = 1'000'000;

ArmConfig config() {
  ArmConfig c;
  c.workspace_min_m = {-0.2, -0.2, -0.1};
  c.workspace_max_m = {0.2, 0.2, 0.3};
  c.command_timeout_s = 0.1;
  return c;
}

ipc::GripperCommand move(std::uint64_t sequence, std::int64_t time_ns, ipc::Vec3 p,
                         ipc::PoseReference reference = ipc::PoseReference::kAbsolute) {
  ipc::GripperCommand c;
  c.sequence = sequence;
  c.time_ns = time_ns;
  c.mode = ipc::CommandMode::kMove;
  c.reference = reference;
  c.position_m = p;
  return c;
}

TEST(CommandGate, AbsoluteMoveInsideTheWorkspaceIsTheTarget) {
  CommandGate gate(config());
  const GateDecision d =
      gate.accept(move(1, 10 * kMs, {0.1, 0.0, 0.05}), 1, Eigen::Isometry3d::Identity(), 10 * kMs);
  ASSERT_EQ(d.verdict, GateVerdict::kMove);
  EXPECT_TRUE(d.target.translation().isApprox(Eigen::Vector3d(0.1, 0.0, 0.05)));
  EXPECT_TRUE(d.target.linear().isApprox(Eigen::Matrix3d::Identity()));
  EXPECT_EQ(gate.last_sequence(), 1U);
}

TEST(CommandGate, AnIncrementIsComposedWithTheCurrentTarget) {
  CommandGate gate(config());
  Eigen::Isometry3d current = Eigen::Isometry3d::Identity();
  current.translation() = Eigen::Vector3d(0.05, 0.05, 0.1);
  current.linear() = Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitX()).toRotationMatrix();
  ipc::GripperCommand c = move(1, 0, {0.01, -0.02, 0.0}, ipc::PoseReference::kIncrement);
  const Eigen::Quaterniond qz(Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitZ()));
  c.orientation = {qz.w(), qz.x(), qz.y(), qz.z()};
  const GateDecision d = gate.accept(c, 1, current, 0);
  ASSERT_EQ(d.verdict, GateVerdict::kMove);
  EXPECT_TRUE(d.target.translation().isApprox(Eigen::Vector3d(0.06, 0.03, 0.1)));
  // Pre-multiplied: the rotation is about the cell's z axis.
  EXPECT_TRUE(d.target.linear().isApprox(qz.toRotationMatrix() * current.linear()));
}

TEST(CommandGate, OutsideTheWorkspaceIsRefusedNeverClipped) {
  CommandGate gate(config());
  const GateDecision d = gate.accept(move(1, 0, {0.25, 0.0, 0.0}), 1, Eigen::Isometry3d::Identity(), 0);
  EXPECT_EQ(d.verdict, GateVerdict::kRejected);
  EXPECT_EQ(d.fault_bits, ipc::ArmFault::kCommandRejected | ipc::ArmFault::kWorkspaceLimit);
}

TEST(CommandGate, NonFiniteOrNonUnitIsRejected) {
  CommandGate gate(config());
  ipc::GripperCommand c = move(1, 0, {NAN, 0.0, 0.0});
  EXPECT_EQ(gate.accept(c, 1, Eigen::Isometry3d::Identity(), 0).verdict, GateVerdict::kRejected);
  c = move(2, 0, {0.0, 0.0, 0.0});
  c.orientation = {1.0, 0.1, 0.0, 0.0};
  const GateDecision d = gate.accept(c, 1, Eigen::Isometry3d::Identity(), 0);
  EXPECT_EQ(d.verdict, GateVerdict::kRejected);
  EXPECT_EQ(d.fault_bits, ipc::ArmFault::kCommandRejected);
  c = move(3, 0, {0.0, 0.0, 0.0});
  c.mode = static_cast<ipc::CommandMode>(9);
  EXPECT_EQ(gate.accept(c, 1, Eigen::Isometry3d::Identity(), 0).verdict, GateVerdict::kRejected);
}

TEST(CommandGate, RepeatsAreIgnoredUntilANewGeneration) {
  CommandGate gate(config());
  EXPECT_EQ(gate.accept(move(5, 0, {0, 0, 0}), 1, Eigen::Isometry3d::Identity(), 0).verdict,
            GateVerdict::kMove);
  EXPECT_EQ(gate.accept(move(5, 0, {0, 0, 0}), 1, Eigen::Isometry3d::Identity(), 0).verdict,
            GateVerdict::kRepeat);
  EXPECT_EQ(gate.accept(move(4, 0, {0, 0, 0}), 1, Eigen::Isometry3d::Identity(), 0).verdict,
            GateVerdict::kRepeat);
  // A restarted daemon counts from 1 again in a new generation.
  EXPECT_EQ(gate.accept(move(1, 0, {0, 0, 0}), 2, Eigen::Isometry3d::Identity(), 0).verdict,
            GateVerdict::kMove);
  EXPECT_EQ(gate.last_sequence(), 1U);
}

TEST(CommandGate, StaleCommandsAreIgnored) {
  CommandGate gate(config());
  EXPECT_EQ(gate.accept(move(1, 0, {0, 0, 0}), 1, Eigen::Isometry3d::Identity(), 101 * kMs).verdict,
            GateVerdict::kStale);
  EXPECT_EQ(gate.last_sequence(), 0U);
  EXPECT_FALSE(gate.timed_out(500 * kMs));  // nothing accepted yet: nothing to time out
}

TEST(CommandGate, QuietAfterACommandIsATimeout) {
  CommandGate gate(config());
  ipc::GripperCommand hold;
  hold.sequence = 1;
  hold.time_ns = 0;
  hold.mode = ipc::CommandMode::kHold;
  hold.gripper = ipc::GripperAction::kClose;
  const GateDecision d = gate.accept(hold, 1, Eigen::Isometry3d::Identity(), 0);
  EXPECT_EQ(d.verdict, GateVerdict::kHold);
  EXPECT_EQ(d.gripper, ipc::GripperAction::kClose);
  EXPECT_FALSE(gate.timed_out(100 * kMs));
  EXPECT_TRUE(gate.timed_out(100 * kMs + 1));
  ipc::GripperCommand stop = hold;
  stop.sequence = 2;
  stop.time_ns = 150 * kMs;
  stop.mode = ipc::CommandMode::kQuickStop;
  EXPECT_EQ(gate.accept(stop, 1, Eigen::Isometry3d::Identity(), 150 * kMs).verdict, GateVerdict::kQuickStop);
  EXPECT_FALSE(gate.timed_out(200 * kMs));
}

TEST(CommandGate, AcceptAllocatesNothing) {
  CommandGate gate(config());
  test_support::AllocationCounter counter;
  for (std::uint64_t i = 1; i <= 100; ++i) {
    (void)gate.accept(move(i, 0, {0.001 * static_cast<double>(i % 10), 0, 0}, ipc::PoseReference::kIncrement),
                      1, Eigen::Isometry3d::Identity(), 0);
  }
  EXPECT_EQ(counter.allocations(), 0U);
}

}  // namespace
}  // namespace softgrasp::arm
