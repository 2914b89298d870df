#include "softgrasp/canopen/pdo.hpp"

#include <gtest/gtest.h>

#include "scripted_node.hpp"
#include "softgrasp/canopen/sdo_session.hpp"
#include "softgrasp/core/error.hpp"
#include "softgrasp/test_support/alloc_counter.hpp"

namespace softgrasp::canopen {
namespace {

using can::make_frame;
using testing::expect_download;
using testing::expect_download_aborted;

using Bus = testing::ScriptedBus;
using testing::ticking_clock;

constexpr NodeId kNode = 5;

TEST(Pdo, MappingValuePacksIndexSubAndBits) {
  EXPECT_EQ(mapping_value({0x6040, 0x00, 16}), 0x60400010U);
  EXPECT_EQ(mapping_value({0x607A, 0x00, 32}), 0x607A0020U);
  EXPECT_EQ(mapping_value({0x2001, 0x03, 8}), 0x20010308U);
}

TEST(Pdo, ArmMappingFollowsTheProcedureFrameByFrame) {
  Bus b;
  testing::expect_arm_pdos(b.node, kNode);
  SdoSession session(*b.channel, kNode, 50'000'000, &ticking_clock);
  configure_arm_pdos(session);
  EXPECT_TRUE(b.node.mismatches().empty()) << b.node.mismatches().front();
  EXPECT_TRUE(b.node.finished()) << "stopped at step " << b.node.step();
  // The first frame, spelled out: 0x1400:01 = 0x80000205.
  ASSERT_FALSE(b.node.received().empty());
  EXPECT_EQ(b.node.received().front(), "605 [8] 23 00 14 01 05 02 00 80");
}

TEST(Pdo, ARefusedMappingThrowsNamingTheObject) {
  Bus b;
  expect_download(b.node, kNode, 0x1400, 1, 0x80000205U, 4);
  expect_download(b.node, kNode, 0x1600, 0, 0, 1);
  expect_download_aborted(b.node, kNode, 0x1600, 1, 0x60400010U, 4, 0x06040041);
  SdoSession session(*b.channel, kNode, 50'000'000, &ticking_clock);
  try {
    configure_arm_pdos(session);
    FAIL() << "no exception";
  } catch (const core::SystemError& e) {
    EXPECT_STREQ(e.what(),
                 "CANopen node 5: SDO download to 0x1600:01 aborted by the node: 0x06040041 object cannot be "
                 "mapped to the PDO");
  }
}

TEST(Pdo, ImpossibleConfigsAreInputErrors) {
  Bus b;
  SdoSession session(*b.channel, kNode, 50'000'000, &ticking_clock);
  const std::array<PdoEntry, 3> too_long{{{0x6064, 0, 32}, {0x606C, 0, 32}, {0x6041, 0, 16}}};
  EXPECT_THROW(configure_pdo(session, {PdoDirection::kTransmit, 1, 0x185, 1, too_long}), core::InputError);
  EXPECT_THROW(configure_pdo(session, {PdoDirection::kTransmit, 5, 0x185, 1, arm_pdo::kTpdo2}),
               core::InputError);
  EXPECT_THROW(configure_pdo(session, {PdoDirection::kTransmit, 1, 0x185, 1, {}}), core::InputError);
  EXPECT_TRUE(b.node.received().empty());
}

TEST(Pdo, EncodersAndDecodersAreLittleEndian) {
  const can::CanFrame rpdo = encode_rpdo1(3, {0x000F, -2});
  EXPECT_TRUE(can::same_bytes(rpdo, make_frame(0x203, {0x0F, 0x00, 0xFE, 0xFF, 0xFF, 0xFF})));
  ArmFeedback feedback;
  ASSERT_TRUE(decode_tpdo1(make_frame(0x183, {0x37, 0x12, 0x78, 0x56, 0x34, 0x12}), feedback));
  EXPECT_EQ(feedback.statusword, 0x1237);
  EXPECT_EQ(feedback.position_actual, 0x12345678);
  ASSERT_TRUE(decode_tpdo2(make_frame(0x283, {0x00, 0xFF, 0xFF, 0xFF}), feedback));
  EXPECT_EQ(feedback.velocity_actual, -256);
  EXPECT_FALSE(decode_tpdo1(make_frame(0x183, {0x37, 0x12, 0x78}), feedback));
  EXPECT_EQ(feedback.statusword, 0x1237) << "unchanged";
  test_support::AllocationCounter counter;
  for (int i = 0; i < 10; ++i) {
    (void)encode_rpdo1(3, {0x000F, i});
    (void)decode_tpdo1(rpdo, feedback);
  }
  EXPECT_EQ(counter.allocations(), 0U);
}

}  // namespace
}  // namespace softgrasp::canopen
