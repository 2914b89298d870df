// The driver's cycle against the mock backend: simulated CiA 402 drives on
// the virtual bus, booted and run by the real CANopen master, time stepped
// by hand (one SYNC per step).

#include "softgrasp/arm/arm_cycle.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <functional>
#include <memory>
#include <vector>

#include "softgrasp/arm/arm_bus.hpp"
#include "softgrasp/arm/arm_config_loader.hpp"
#include "softgrasp/canopen/protocol.hpp"
#include "softgrasp/canopen_sim/simulated_drive.hpp"
#include "softgrasp/canopen_sim/simulated_gripper.hpp"
#include "softgrasp/kinematics/forward_kinematics.hpp"
#include "softgrasp/test_support/alloc_counter.hpp"

namespace softgrasp::arm {
namespace {

using ::testing::HasSubstr;

std::int64_t g_now_ns = 0;
bool g_ticking = false;
/// Steps by hand; while booting, every read moves time on by 20 µs so the
/// blocking SDO session's timeouts and the drives' boot-up frames progress.
std::int64_t test_clock() noexcept {
  if (g_ticking) g_now_ns += 20'000;
  return g_now_ns;
}

constexpr std::int64_t kPeriodNs = 1'000'000;

class MockArm {
 public:
  explicit MockArm(const std::function<void(ArmConfig&)>& edit = {}) {
    config_ = load_arm_config(SOFTGRASP_SOURCE_DIR "/config/arms/mock_arm.yaml");
    if (edit) edit(config_);
    g_now_ns = 0;
    bus_ = std::make_unique<ArmBus>(config_, &test_clock);
    g_ticking = true;
    bus_->boot();
    g_ticking = false;
    cycle_ = std::make_unique<ArmCycle>(config_, g_now_ns);
    received_.reserve(1024);
  }

  CycleOutputs step(std::span<const ipc::GripperCommand> commands = {}) {
    g_now_ns += kPeriodNs;
    received_.clear();
    can::CanFrame frame;
    while (bus_->channel().receive(frame) == can::IoStatus::kOk) received_.push_back(frame);
    const CycleInputs in{g_now_ns, received_, commands, generation_, bus_->channel().bus_state()};
    CycleOutputs out;
    cycle_->step(in, out);
    for (const can::CanFrame& f : out.frames) (void)bus_->channel().send(f);
    last_ = out.state;
    reason_ = std::string(out.reason);
    return out;
  }

  /// Steps with one fresh command each cycle (as softgraspd sends one per tick) until `done` or `max_steps`.
  bool run(const std::function<bool(const ipc::ArmState&)>& done, int max_steps,
           const std::function<ipc::GripperCommand()>& command = {}) {
    for (int i = 0; i < max_steps; ++i) {
      if (command) {
        const ipc::GripperCommand c = command();
        step(std::span(&c, 1));
      } else {
        step();
      }
      if (done(last_)) return true;
    }
    return false;
  }

  ipc::GripperCommand command(ipc::CommandMode mode, Eigen::Vector3d p = Eigen::Vector3d::Zero(),
                              ipc::GripperAction gripper = ipc::GripperAction::kKeep) {
    ipc::GripperCommand c;
    c.sequence = ++sequence_;
    c.time_ns = g_now_ns + kPeriodNs;  // the step that reads it
    c.mode = mode;
    c.reference = ipc::PoseReference::kAbsolute;
    c.gripper = gripper;
    c.position_m = {p.x(), p.y(), p.z()};
    c.orientation = last_.gripper_orientation;  // as softgraspd: keep the measured orientation
    return c;
  }

  bool until_ready() {
    return run([](const ipc::ArmState& s) { return s.driver_state == ipc::DriverState::kReady; }, 2000);
  }

  [[nodiscard]] Eigen::Vector3d position() const {
    return {last_.gripper_position_m.x, last_.gripper_position_m.y, last_.gripper_position_m.z};
  }

  ArmConfig config_;
  std::unique_ptr<ArmBus> bus_;
  std::unique_ptr<ArmCycle> cycle_;
  std::vector<can::CanFrame> received_;
  ipc::ArmState last_;
  std::string reason_;
  std::uint64_t sequence_ = 0;
  std::uint64_t generation_ = 1;
};

TEST(ArmCycle, BootsEnablesAndReportsTheMeasuredPose) {
  MockArm arm;
  ASSERT_TRUE(arm.until_ready()) << arm.reason_;
  EXPECT_EQ(arm.last_.fault_bits, 0U);
  // The shipped mock arm starts with the jaws at (0, 0, 0.07) m, pointing down.
  EXPECT_NEAR(arm.position().x(), 0.0, 1e-4);
  EXPECT_NEAR(arm.position().y(), 0.0, 1e-4);
  EXPECT_NEAR(arm.position().z(), 0.07, 1e-4);
  EXPECT_EQ(arm.last_.grasp_state, ipc::GraspState::kOpen);
  EXPECT_NEAR(arm.last_.gripper_opening_m, 0.02, 1e-5);
  EXPECT_THAT(arm.reason_, HasSubstr("every drive in Operation enabled"));
}

TEST(ArmCycle, AnAbsoluteMoveIsReachedWithinTheJointLimits) {
  MockArm arm;
  ASSERT_TRUE(arm.until_ready());
  const Eigen::Vector3d goal(0.02, -0.01, 0.06);
  std::uint64_t sent = 0;
  const bool reached = arm.run(
      [&](const ipc::ArmState& s) {
        return (Eigen::Vector3d(s.gripper_position_m.x, s.gripper_position_m.y, s.gripper_position_m.z) -
                goal)
                   .norm() < 2e-4;
      },
      3000,
      [&] {
        ++sent;
        return arm.command(ipc::CommandMode::kMove, goal);
      });
  ASSERT_TRUE(reached) << arm.reason_ << " at " << arm.position().transpose();
  // Within the joints' acceleration limits 2.4 cm take tens of SYNCs, not one.
  EXPECT_GT(sent, 30U);
  EXPECT_EQ(arm.last_.driver_state, ipc::DriverState::kMoving);
  EXPECT_EQ(arm.last_.last_command_sequence, arm.sequence_);
  EXPECT_EQ(arm.last_.fault_bits, 0U);
}

TEST(ArmCycle, TargetsOutsideTheWorkspaceAreRefusedNotClipped) {
  MockArm arm;
  ASSERT_TRUE(arm.until_ready());
  const Eigen::Vector3d start = arm.position();
  const ipc::GripperCommand outside = arm.command(ipc::CommandMode::kMove, Eigen::Vector3d(0.3, 0.0, 0.05));
  arm.step(std::span(&outside, 1));
  EXPECT_EQ(arm.last_.fault_bits, ipc::ArmFault::kCommandRejected | ipc::ArmFault::kWorkspaceLimit);
  EXPECT_THAT(arm.reason_, HasSubstr("outside the workspace"));
  for (int i = 0; i < 50; ++i) arm.step();
  EXPECT_LT((arm.position() - start).norm(), 1e-5);  // nothing moved
  // The next good command clears the refusal.
  const ipc::GripperCommand hold = arm.command(ipc::CommandMode::kHold);
  arm.step(std::span(&hold, 1));
  EXPECT_EQ(arm.last_.fault_bits, 0U);
}

TEST(ArmCycle, NoFreshCommandQuickStopsAndAHoldResumes) {
  MockArm arm([](ArmConfig& c) { c.command_timeout_s = 0.05; });
  ASSERT_TRUE(arm.until_ready());
  const Eigen::Vector3d goal(0.05, 0.0, 0.07);
  ASSERT_FALSE(arm.run([](const ipc::ArmState&) { return false; }, 100,
                       [&] { return arm.command(ipc::CommandMode::kMove, goal); }));
  ASSERT_EQ(arm.last_.driver_state, ipc::DriverState::kMoving);
  // The daemon goes quiet mid-move.
  ASSERT_TRUE(
      arm.run([](const ipc::ArmState& s) { return s.driver_state == ipc::DriverState::kQuickStopped; }, 60));
  EXPECT_EQ(arm.last_.fault_bits, ipc::ArmFault::kCommandTimeout);
  EXPECT_THAT(arm.reason_, HasSubstr("no command for 0.05 s"));
  // The drives stop (CiA 402 quick stop), the arm does not drift on.
  for (int i = 0; i < 300; ++i) arm.step();
  const Eigen::Vector3d stopped = arm.position();
  for (int i = 0; i < 100; ++i) arm.step();
  EXPECT_LT((arm.position() - stopped).norm(), 1e-6);
  EXPECT_GT((goal - stopped).norm(), 1e-3);  // it did not get there
  // A hold resumes.
  ASSERT_TRUE(arm.run([](const ipc::ArmState& s) { return s.driver_state == ipc::DriverState::kHolding; },
                      500, [&] { return arm.command(ipc::CommandMode::kHold); }));
  EXPECT_EQ(arm.last_.fault_bits, 0U);
}

TEST(ArmCycle, AnEmcyFaultsTheArmAndAHoldClearsItOnceTheCauseIsGone) {
  MockArm arm;
  ASSERT_TRUE(arm.until_ready());
  arm.bus_->mock_joint(2)->inject_fault(canopen::emcy_code::kDriveTemperature,
                                        canopen::error_register::kTemperature);
  ASSERT_TRUE(
      arm.run([](const ipc::ArmState& s) { return s.driver_state == ipc::DriverState::kFault; }, 100));
  EXPECT_NE(arm.last_.fault_bits & ipc::ArmFault::kInternal, 0U);
  EXPECT_THAT(arm.reason_, HasSubstr("joint 2 (node 3): EMCY 0x4310"));
  // Moves are refused while in fault.
  const ipc::GripperCommand move =
      arm.command(ipc::CommandMode::kMove, arm.position() + Eigen::Vector3d(0.01, 0, 0));
  arm.step(std::span(&move, 1));
  EXPECT_EQ(arm.last_.driver_state, ipc::DriverState::kFault);
  arm.bus_->mock_joint(2)->clear_fault_cause();
  ASSERT_TRUE(arm.run([](const ipc::ArmState& s) { return s.driver_state == ipc::DriverState::kHolding; },
                      2000, [&] { return arm.command(ipc::CommandMode::kHold); }))
      << arm.reason_;
  EXPECT_EQ(arm.last_.fault_bits, 0U);
}

TEST(ArmCycle, ALostHeartbeatIsABusFault) {
  MockArm arm;
  ASSERT_TRUE(arm.until_ready());
  arm.bus_->mock_joint(4)->set_silence(canopen_sim::Silence::kHeartbeat);
  ASSERT_TRUE(
      arm.run([](const ipc::ArmState& s) { return s.driver_state == ipc::DriverState::kFault; }, 400));
  EXPECT_NE(arm.last_.fault_bits & ipc::ArmFault::kBusError, 0U);
  EXPECT_THAT(arm.reason_, HasSubstr("joint 4 (node 5): heartbeat lost"));
}

TEST(ArmCycle, BusOffIsABusFault) {
  MockArm arm;
  ASSERT_TRUE(arm.until_ready());
  arm.bus_->mock_bus()->set_bus_off(true);
  arm.step();
  EXPECT_EQ(arm.last_.driver_state, ipc::DriverState::kFault);
  EXPECT_NE(arm.last_.fault_bits & ipc::ArmFault::kBusError, 0U);
  EXPECT_THAT(arm.reason_, HasSubstr("bus-off"));
}

TEST(ArmCycle, ClosingOnTissueIsAGraspAndOpeningReleases) {
  MockArm arm;
  ASSERT_TRUE(arm.until_ready());
  ASSERT_TRUE(arm.run([](const ipc::ArmState& s) { return s.grasp_state == ipc::GraspState::kGrasped; }, 2000,
                      [&] {
                        return arm.command(ipc::CommandMode::kHold, Eigen::Vector3d::Zero(),
                                           ipc::GripperAction::kClose);
                      }))
      << arm.reason_;
  EXPECT_NEAR(arm.last_.gripper_opening_m, 0.004, 2e-4);  // the shipped object width
  EXPECT_EQ(arm.last_.driver_state, ipc::DriverState::kHolding);
  arm.bus_->mock_gripper()->remove_object();
  ASSERT_TRUE(arm.run([](const ipc::ArmState& s) { return s.grasp_state == ipc::GraspState::kOpen; }, 2000,
                      [&] {
                        return arm.command(ipc::CommandMode::kHold, Eigen::Vector3d::Zero(),
                                           ipc::GripperAction::kOpen);
                      }));
  EXPECT_EQ(arm.last_.fault_bits, 0U);
}

TEST(ArmCycle, ClosingOnNothingIsClosedEmpty) {
  MockArm arm([](ArmConfig& c) { c.mock.object_width_m = 0.0; });
  ASSERT_TRUE(arm.until_ready());
  ASSERT_TRUE(arm.run(
      [](const ipc::ArmState& s) { return s.grasp_state == ipc::GraspState::kClosedEmpty; }, 2000,
      [&] {
        return arm.command(ipc::CommandMode::kHold, Eigen::Vector3d::Zero(), ipc::GripperAction::kClose);
      }));
}

TEST(ArmCycle, ShutdownQuickStopsThenDisablesEveryDrive) {
  MockArm arm;
  ASSERT_TRUE(arm.until_ready());
  arm.cycle_->begin_shutdown();
  for (int i = 0; i < 2000 && !arm.cycle_->shutdown_complete(); ++i) arm.step();
  ASSERT_TRUE(arm.cycle_->shutdown_complete());
  for (std::size_t i = 0; i < arm.cycle_->master().size(); ++i) {
    const auto state = canopen::decode_statusword(arm.cycle_->master().status(i).feedback.statusword);
    EXPECT_NE(state, canopen::DriveState::kOperationEnabled) << "node index " << i;
  }
}

TEST(ArmCycle, AFaultDuringShutdownDoesNotStopTheShutdown) {
  MockArm arm;
  ASSERT_TRUE(arm.until_ready());
  arm.cycle_->begin_shutdown();
  arm.bus_->mock_joint(1)->inject_fault(canopen::emcy_code::kDcLinkUnderVoltage,
                                        canopen::error_register::kVoltage);
  for (int i = 0; i < 2000 && !arm.cycle_->shutdown_complete(); ++i) arm.step();
  EXPECT_TRUE(arm.cycle_->shutdown_complete());
  EXPECT_EQ(arm.last_.driver_state, ipc::DriverState::kFault);  // and it says why
  EXPECT_THAT(arm.reason_, HasSubstr("EMCY 0x3220"));
}

TEST(ArmCycle, StepAllocatesNothing) {
  MockArm arm;
  ASSERT_TRUE(arm.until_ready());
  const Eigen::Vector3d goal(0.01, 0.01, 0.065);
  std::vector<ipc::GripperCommand> commands;
  for (int i = 0; i < 200; ++i) commands.push_back(arm.command(ipc::CommandMode::kMove, goal));
  // The test's own frame buffer is reserved; the bus and the nodes are set up.
  test_support::AllocationCounter counter;
  for (int i = 0; i < 200; ++i) {
    commands[static_cast<std::size_t>(i)].time_ns = g_now_ns + kPeriodNs;
    arm.step(std::span(&commands[static_cast<std::size_t>(i)], 1));
  }
  EXPECT_EQ(counter.allocations(), 0U);
  EXPECT_EQ(arm.last_.driver_state, ipc::DriverState::kMoving);
}

}  // namespace
}  // namespace softgrasp::arm
