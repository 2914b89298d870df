#include "softgrasp/canopen/boot.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "scripted_node.hpp"
#include "softgrasp/canopen/sdo_session.hpp"
#include "softgrasp/canopen/units.hpp"
#include "softgrasp/core/error.hpp"

namespace softgrasp::canopen {
namespace {

using can::make_frame;
using testing::expect_download;
using testing::expect_download_aborted;
using testing::expect_upload;

using Bus = testing::ScriptedBus;
using testing::ticking_clock;

constexpr NodeId kNode = 3;

BootSettings settings() {
  BootSettings s;
  s.node = kNode;
  s.heartbeat_period_ms = 100;
  s.following_error_window = 5000;
  return s;
}

/// A drive that boots and answers the sequence up to the PDO mapping (or up to 0x1000 if it is no drive).
void expect_until_mode(testing::ScriptedNode& node, std::uint32_t device_type = 0x00020192) {
  node.expect(make_frame(0x000, {0x82, kNode}), {make_frame(0x703, {0x00})});
  expect_upload(node, kNode, 0x1000, 0, device_type, 4);
  if ((device_type & 0xFFFF) != 0x0192) return;
  expect_download(node, kNode, 0x1017, 0, 100, 2);
  testing::expect_arm_pdos(node, kNode);
}

TEST(Boot, RunsTheSequenceFrameByFrame) {
  Bus b;
  expect_until_mode(b.node);
  expect_download(b.node, kNode, 0x6060, 0, 8, 1);
  expect_upload(b.node, kNode, 0x6061, 0, 8, 1);
  expect_download(b.node, kNode, 0x6065, 0, 5000, 4);
  b.node.expect(make_frame(0x000, {0x01, kNode}), {make_frame(0x703, {0x05})});
  const BootReport report = boot_node(*b.channel, settings(), &ticking_clock);
  EXPECT_TRUE(b.node.mismatches().empty()) << b.node.mismatches().front();
  EXPECT_TRUE(b.node.finished()) << "stopped at step " << b.node.step();
  EXPECT_EQ(report.device_type, 0x00020192U);
  EXPECT_EQ(report.mode, OperationMode::kCyclicSynchronousPosition);
  ASSERT_GE(b.node.received().size(), 2U);
  EXPECT_EQ(b.node.received().front(), "000 [2] 82 03");
  EXPECT_EQ(b.node.received().back(), "000 [2] 01 03");
}

TEST(Boot, TheGripperBootsInProfilePositionWithoutAWindow) {
  Bus b;
  expect_until_mode(b.node);
  expect_download(b.node, kNode, 0x6060, 0, 1, 1);
  expect_upload(b.node, kNode, 0x6061, 0, 1, 1);
  b.node.expect(make_frame(0x000, {0x01, kNode}));
  BootSettings s = settings();
  s.mode = OperationMode::kProfilePosition;
  s.following_error_window = 0;
  EXPECT_EQ(boot_node(*b.channel, s, &ticking_clock).mode, OperationMode::kProfilePosition);
  EXPECT_TRUE(b.node.finished());
}

TEST(Boot, ANodeThatNeverBootsIsASystemErrorNamingItAndTheWait) {
  Bus b;
  b.node.expect(make_frame(0x000, {0x82, kNode}));  // silence
  try {
    boot_node(*b.channel, settings(), &ticking_clock);
    FAIL() << "no exception";
  } catch (const core::SystemError& e) {
    EXPECT_STREQ(e.what(),
                 "CANopen node 3 did not boot: no boot-up frame (0x703 [00]) within 2000 ms after NMT reset "
                 "communication on virtual:master");
  }
}

TEST(Boot, ARefusedModeIsReportedByObjectAndAbortName) {
  Bus b;
  expect_until_mode(b.node);
  expect_download_aborted(b.node, kNode, 0x6060, 0, 8, 1, 0x06090030);
  try {
    boot_node(*b.channel, settings(), &ticking_clock);
    FAIL() << "no exception";
  } catch (const core::SystemError& e) {
    EXPECT_STREQ(e.what(),
                 "CANopen node 3: SDO download to 0x6060:00 aborted by the node: 0x06090030 value range of "
                 "parameter exceeded");
  }
  EXPECT_TRUE(b.node.finished()) << "no NMT start after the failure";
}

TEST(Boot, AModeThatDoesNotShowIsReported) {
  Bus b;
  expect_until_mode(b.node);
  expect_download(b.node, kNode, 0x6060, 0, 8, 1);
  expect_upload(b.node, kNode, 0x6061, 0, 1, 1);
  try {
    boot_node(*b.channel, settings(), &ticking_clock);
    FAIL() << "no exception";
  } catch (const core::SystemError& e) {
    EXPECT_THAT(e.what(),
                ::testing::HasSubstr("0x6061:00 modes of operation display = 1 after writing 0x6060:00 = 8"));
  }
}

TEST(Boot, ADeviceThatIsNotADriveIsAnInputError) {
  Bus b;
  expect_until_mode(b.node, 0x00000191);  // CiA 401 I/O module
  try {
    boot_node(*b.channel, settings(), &ticking_clock);
    FAIL() << "no exception";
  } catch (const core::InputError& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("CANopen node 3: device type 0x1000:00 = 0x00000191"));
    EXPECT_THAT(e.what(), ::testing::HasSubstr("expected 402 (0x0192"));
  }
}

TEST(Units, ScaleFromTheFactorGroupAndItsReadBack) {
  Bus b;
  // 4096 increments per motor revolution, gear 100:1, feed 1'000'000 units per shaft revolution.
  expect_upload(b.node, kNode, 0x608F, 1, 4096, 4);
  expect_upload(b.node, kNode, 0x608F, 2, 1, 4);
  expect_upload(b.node, kNode, 0x6091, 1, 100, 4);
  expect_upload(b.node, kNode, 0x6091, 2, 1, 4);
  expect_upload(b.node, kNode, 0x6092, 1, 1'000'000, 4);
  expect_upload(b.node, kNode, 0x6092, 2, 1, 4);
  SdoSession session(*b.channel, kNode, 100'000'000, &ticking_clock);
  const FactorGroup group = read_factor_group(session);
  EXPECT_TRUE(b.node.finished());
  EXPECT_NEAR(increments_per_radian(group), 409600.0 / (2 * std::numbers::pi), 1e-6);
  const PositionScale scale = PositionScale::from_factor_group(group, kNode);
  EXPECT_NEAR(scale.units_per_radian(), 1e6 / (2 * std::numbers::pi), 1e-9);
  EXPECT_EQ(scale.to_units(std::numbers::pi), 500'000);
  EXPECT_NEAR(scale.to_radians(250'000), std::numbers::pi / 2, 1e-12);
  EXPECT_EQ(scale.to_units(1e9), std::numeric_limits<std::int32_t>::max());
  EXPECT_EQ(scale.to_units(-1e9), std::numeric_limits<std::int32_t>::min());
  EXPECT_THROW(PositionScale::from_factor_group(FactorGroup{}, kNode), core::InputError);
  EXPECT_THROW(PositionScale::from_units_per_radian(0.0, "arm.yaml: joints[0].counts_per_radian"),
               core::InputError);
  EXPECT_EQ(PositionScale::from_units_per_radian(1000.0, "x").to_units(-0.0015), -2);
}

}  // namespace
}  // namespace softgrasp::canopen
