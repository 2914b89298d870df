#include "softgrasp/canopen/cia402_drive.hpp"

#include <gtest/gtest.h>

#include "softgrasp/test_support/alloc_counter.hpp"

namespace softgrasp::canopen {
namespace {

namespace ev = drive_event;

// Statuswords as a drive sends them (bit 9 remote, bit 4 voltage enabled where set).
constexpr std::uint16_t kSwNotReady = 0x0200;
constexpr std::uint16_t kSwSwitchOnDisabled = 0x0250;
constexpr std::uint16_t kSwReady = 0x0231;
constexpr std::uint16_t kSwSwitchedOn = 0x0233;
constexpr std::uint16_t kSwEnabled = 0x1237;
constexpr std::uint16_t kSwQuickStop = 0x0217;
constexpr std::uint16_t kSwFaultReaction = 0x021F;
constexpr std::uint16_t kSwFault = 0x0218;

constexpr std::int64_t kCycle = 1'000'000;  // 1 kHz

/// Drives a Cia402Drive cycle by cycle on a 1 ms clock.
struct Harness {
  explicit Harness(DriveSettings settings = {}) : drive(settings) {}
  DriveCommand step(std::uint16_t statusword, std::int32_t actual = 1000, std::int32_t commanded = 5000) {
    now += kCycle;
    return drive.step(statusword, actual, commanded, now);
  }
  Cia402Drive drive;
  std::int64_t now = 0;
};

TEST(Cia402Drive, EnablesThroughTheStandardPathWithoutATargetJump) {
  Harness h;
  h.drive.request(DriveRequest::kEnable);
  DriveCommand c = h.step(kSwNotReady);
  EXPECT_EQ(c.controlword, 0x0000);
  c = h.step(kSwSwitchOnDisabled);
  EXPECT_EQ(c.controlword, 0x0006);  // shutdown
  EXPECT_EQ(c.target_position, 1000);
  c = h.step(kSwReady);
  EXPECT_EQ(c.controlword, 0x0007);  // switch on
  c = h.step(kSwSwitchedOn);
  EXPECT_EQ(c.controlword, 0x000F);  // enable operation
  EXPECT_EQ(c.events, 0);
  c = h.step(kSwEnabled, 1002);
  EXPECT_EQ(c.controlword, 0x000F);
  EXPECT_EQ(c.events, ev::kEnabled);
  EXPECT_EQ(c.target_position, 1002) << "the enabling cycle holds the actual position";
  EXPECT_FALSE(h.drive.following());
  c = h.step(kSwEnabled, 1002, 1003);
  EXPECT_TRUE(h.drive.following());
  EXPECT_EQ(c.target_position, 1003);
  EXPECT_EQ(c.events, 0);
  EXPECT_EQ(h.drive.state(), DriveState::kOperationEnabled);
  EXPECT_FALSE(h.drive.faulted());
}

TEST(Cia402Drive, DisableSendsDisableVoltageAndReportsLeavingOperationEnabled) {
  Harness h;
  h.drive.request(DriveRequest::kEnable);
  h.step(kSwEnabled);
  h.step(kSwEnabled);
  h.drive.request(DriveRequest::kDisable);
  DriveCommand c = h.step(kSwEnabled, 1000, 1001);
  EXPECT_EQ(c.controlword, 0x0000);
  EXPECT_EQ(c.target_position, 1000) << "not following once disable is requested";
  c = h.step(kSwSwitchOnDisabled);
  EXPECT_EQ(c.controlword, 0x0000);
  EXPECT_EQ(c.events, ev::kDisabled);
}

TEST(Cia402Drive, QuickStopThenEnableAgainThroughSwitchOnDisabled) {
  Harness h;
  h.drive.request(DriveRequest::kEnable);
  h.step(kSwEnabled);
  h.drive.request(DriveRequest::kQuickStop);
  DriveCommand c = h.step(kSwEnabled);
  EXPECT_EQ(c.controlword, 0x0002);
  c = h.step(kSwQuickStop);
  EXPECT_EQ(c.controlword, 0x0002);
  EXPECT_EQ(c.events, ev::kQuickStopEntered | ev::kDisabled);
  // Quick stop active is a goal: no transition timeout however long it lasts.
  for (int i = 0; i < 1000; ++i) EXPECT_EQ(h.step(kSwQuickStop).events, 0);
  c = h.step(kSwSwitchOnDisabled);  // option code 2: the drive ends in switch on disabled
  EXPECT_EQ(c.controlword, 0x0002);
  h.drive.request(DriveRequest::kEnable);
  c = h.step(kSwSwitchOnDisabled);
  EXPECT_EQ(c.controlword, 0x0006);
}

TEST(Cia402Drive, EnableFromQuickStopActiveGoesThroughDisableVoltage) {
  Harness h;
  h.drive.request(DriveRequest::kEnable);
  DriveCommand c = h.step(kSwQuickStop);
  EXPECT_EQ(c.controlword, 0x0000);
  c = h.step(kSwSwitchOnDisabled);
  EXPECT_EQ(c.controlword, 0x0006);
}

TEST(Cia402Drive, FaultThenFaultResetThenEnabled) {
  Harness h;
  h.drive.request(DriveRequest::kEnable);
  h.step(kSwEnabled);
  h.step(kSwEnabled);
  DriveCommand c = h.step(kSwFaultReaction);
  EXPECT_EQ(c.events, ev::kFaultEntered | ev::kDisabled);
  EXPECT_EQ(c.controlword, 0x0000);
  EXPECT_TRUE(h.drive.faulted());
  EXPECT_EQ(h.drive.requested(), DriveRequest::kDisable);
  c = h.step(kSwFault);
  EXPECT_EQ(c.events, 0) << "one event for fault reaction and fault";
  EXPECT_EQ(c.controlword, 0x0000);

  h.drive.request(DriveRequest::kFaultReset);
  c = h.step(kSwFault);
  EXPECT_EQ(c.controlword, 0x0000) << "bit 7 low first";
  c = h.step(kSwFault);
  EXPECT_EQ(c.controlword, 0x0080) << "rising edge";
  c = h.step(kSwFault);
  EXPECT_EQ(c.controlword, 0x0080) << "held";
  c = h.step(kSwSwitchOnDisabled);
  EXPECT_EQ(c.events, ev::kFaultCleared);
  EXPECT_EQ(c.controlword, 0x0006) << "back on the enable path";
  EXPECT_FALSE(h.drive.faulted());
  EXPECT_EQ(h.drive.requested(), DriveRequest::kEnable);
  EXPECT_EQ(h.drive.fault_reset_attempts(), 1);
  EXPECT_EQ(h.step(kSwReady).controlword, 0x0007);
  EXPECT_EQ(h.step(kSwSwitchedOn).controlword, 0x000F);
  EXPECT_EQ(h.step(kSwEnabled).events, ev::kEnabled);
}

TEST(Cia402Drive, FaultResetGivesUpAfterItsAttempts) {
  DriveSettings settings;
  settings.transition_timeout_ns = 3 * kCycle;
  settings.max_fault_reset_attempts = 2;
  Harness h(settings);
  h.step(kSwFault);
  h.drive.request(DriveRequest::kFaultReset);
  std::vector<std::uint16_t> words;
  std::uint16_t events = 0;
  for (int i = 0; i < 12 && (events & ev::kFaultResetFailed) == 0; ++i) {
    const DriveCommand c = h.step(kSwFault);
    words.push_back(c.controlword);
    events |= c.events;
  }
  // Per attempt: one low cycle, then high for the transition timeout (3 cycles) and one more.
  const std::vector<std::uint16_t> expected{0x00, 0x80, 0x80, 0x80, 0x80, 0x00, 0x80, 0x80, 0x80, 0x80, 0x00};
  EXPECT_EQ(words, expected);
  EXPECT_TRUE(events & ev::kFaultResetFailed);
  EXPECT_EQ(h.drive.requested(), DriveRequest::kDisable);
  EXPECT_EQ(h.drive.fault_reset_attempts(), 2);
  EXPECT_EQ(h.step(kSwFault).controlword, 0x0000);
}

TEST(Cia402Drive, TransitionTimeoutLatchesAMasterFaultNamingTheState) {
  DriveSettings settings;
  settings.transition_timeout_ns = 10 * kCycle;
  Harness h(settings);
  h.drive.request(DriveRequest::kEnable);
  DriveCommand c;
  for (int i = 0; i <= 10; ++i) {
    c = h.step(kSwReady);
    ASSERT_EQ(c.controlword, 0x0007) << i;
    ASSERT_EQ(c.events, 0) << i;
  }
  c = h.step(kSwReady);
  EXPECT_EQ(c.events, ev::kTransitionTimeout);
  EXPECT_EQ(c.controlword, 0x0000);
  EXPECT_TRUE(h.drive.faulted());
  EXPECT_EQ(h.drive.fault_reason(), "transition timeout: the drive stayed in 'ready to switch on'");
  EXPECT_EQ(h.drive.requested(), DriveRequest::kDisable);
  for (int i = 0; i < 30; ++i) EXPECT_EQ(h.step(kSwReady).events, 0) << "one event per fault";
  // A fault reset clears the master's own fault and enables again.
  h.drive.request(DriveRequest::kFaultReset);
  c = h.step(kSwReady);
  EXPECT_EQ(c.controlword, 0x0007);
  EXPECT_FALSE(h.drive.faulted());
  EXPECT_EQ(h.drive.requested(), DriveRequest::kEnable);
}

TEST(Cia402Drive, ANewRequestRestartsTheTransitionTimer) {
  DriveSettings settings;
  settings.transition_timeout_ns = 10 * kCycle;
  Harness h(settings);
  for (int i = 0; i < 100; ++i) h.step(kSwReady);  // kDisable: ready is not its goal, but faulted once
  Harness g(settings);
  for (int i = 0; i < 100; ++i) EXPECT_EQ(g.step(kSwSwitchOnDisabled).events, 0);
  g.drive.request(DriveRequest::kEnable);
  for (int i = 0; i < 5; ++i) EXPECT_EQ(g.step(kSwSwitchOnDisabled).events, 0);
  EXPECT_FALSE(g.drive.faulted());
  EXPECT_TRUE(h.drive.faulted()) << "a drive that does not disable times out too";
}

TEST(Cia402Drive, FollowingErrorFromStatuswordBit13OncePerEpisode) {
  Harness h;
  h.drive.request(DriveRequest::kEnable);
  h.step(kSwEnabled);
  h.step(kSwEnabled);
  EXPECT_EQ(h.step(kSwEnabled | sw::kFollowingError).events, ev::kFollowingError);
  EXPECT_TRUE(h.drive.following_error());
  EXPECT_EQ(h.step(kSwEnabled | sw::kFollowingError).events, 0);
  EXPECT_EQ(h.step(kSwEnabled).events, 0);
  EXPECT_FALSE(h.drive.following_error());
  EXPECT_EQ(h.step(kSwEnabled | sw::kFollowingError).events, ev::kFollowingError);
}

TEST(Cia402Drive, FollowingErrorFromTheWindowAfterItsTime) {
  DriveSettings settings;
  settings.following_error_window = 100;
  settings.following_error_time_ns = 5 * kCycle;
  Harness h(settings);
  h.drive.request(DriveRequest::kEnable);
  h.step(kSwEnabled, 0, 0);
  h.step(kSwEnabled, 0, 500);  // target 500 sent
  // The actual lags by 500 > 100: tolerated for 5 ms.
  for (int i = 0; i < 6; ++i) EXPECT_EQ(h.step(kSwEnabled, 0, 500).events, 0) << i;
  EXPECT_EQ(h.step(kSwEnabled, 0, 500).events, ev::kFollowingError);
  EXPECT_EQ(h.step(kSwEnabled, 450, 500).events, 0);
  EXPECT_FALSE(h.drive.following_error());
}

TEST(Cia402Drive, TargetStepsAboveTheLimitAreHeld) {
  DriveSettings settings;
  settings.max_target_step = 50;
  Harness h(settings);
  h.drive.request(DriveRequest::kEnable);
  h.step(kSwEnabled, 1000);
  DriveCommand c = h.step(kSwEnabled, 1000, 1040);
  EXPECT_EQ(c.target_position, 1040);
  c = h.step(kSwEnabled, 1000, 2000);
  EXPECT_EQ(c.target_position, 1040);
  EXPECT_EQ(c.events, ev::kTargetStepLimited);
}

TEST(Cia402Drive, StepAllocatesNothing) {
  Harness h;
  h.drive.request(DriveRequest::kEnable);
  test_support::AllocationCounter counter;
  for (std::uint16_t word :
       {kSwSwitchOnDisabled, kSwReady, kSwSwitchedOn, kSwEnabled, kSwEnabled, kSwFault}) {
    h.step(word);
  }
  h.drive.request(DriveRequest::kFaultReset);
  for (int i = 0; i < 5; ++i) h.step(kSwFault);
  EXPECT_EQ(counter.allocations(), 0U);
}

}  // namespace
}  // namespace softgrasp::canopen

namespace softgrasp::canopen {
namespace {

TEST(ProfilePositionSetpoint, HandsOverAChangedTargetWithTheHandshake) {
  ProfilePositionSetpoint setpoint;
  auto out = setpoint.step(false, 100, 0x0237);
  EXPECT_EQ(out.controlword_bits, 0);
  EXPECT_EQ(out.target_position, 100);
  out = setpoint.step(true, 100, 0x0237);  // same as the held position: nothing to hand over
  EXPECT_EQ(out.controlword_bits, 0x0020);
  out = setpoint.step(true, 500, 0x0237);
  EXPECT_EQ(out.controlword_bits, 0x0030) << "new set-point + change immediately";
  EXPECT_EQ(out.target_position, 500);
  out = setpoint.step(true, 600, 0x0237);  // not acknowledged yet: keep handing 500
  EXPECT_EQ(out.controlword_bits, 0x0030);
  EXPECT_EQ(out.target_position, 500);
  out = setpoint.step(true, 600, 0x1237);  // bit 12: acknowledged
  EXPECT_EQ(out.controlword_bits, 0x0020);
  EXPECT_EQ(out.target_position, 500);
  out = setpoint.step(true, 600, 0x1237);  // acknowledge still high: wait
  EXPECT_EQ(out.controlword_bits, 0x0020);
  out = setpoint.step(true, 600, 0x0237);
  EXPECT_EQ(out.controlword_bits, 0x0030);
  EXPECT_EQ(out.target_position, 600);
  EXPECT_TRUE(setpoint.pending());
  out = setpoint.step(false, 42, 0x0233);  // disabled: dropped
  EXPECT_EQ(out.controlword_bits, 0);
  EXPECT_FALSE(setpoint.pending());
}

}  // namespace
}  // namespace softgrasp::canopen
