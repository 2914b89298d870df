#include "softgrasp/can/socketcan_frame.hpp"

#include <gtest/gtest.h>
#include <linux/can/error.h>

#include <cstring>

#include "check_traffic.hpp"

namespace softgrasp::can {
namespace {

TEST(SocketCanFrame, StandardDataFramesOfEveryLength) {
  for (std::uint8_t n = 0; n <= 8; ++n) {
    const CanFrame f = check::data_frame(0x7FF, false, n);
    const can_frame k = to_can_frame(f);
    EXPECT_EQ(k.can_id, 0x7FFU);
    EXPECT_EQ(k.len, n);
    EXPECT_EQ(std::memcmp(k.data, f.data.data(), n), 0);
    for (std::size_t i = n; i < 8; ++i) EXPECT_EQ(k.data[i], 0) << "padding is zero";
    const auto back = from_can_frame(k);
    ASSERT_TRUE(back);
    EXPECT_TRUE(same_bytes(*back, f));
    EXPECT_EQ(back->data, f.data);
    EXPECT_EQ(back->time_ns, 0);
  }
}

TEST(SocketCanFrame, ExtendedFramesCarryTheEffFlag) {
  const CanFrame f = check::data_frame(0x1FFFFFFF, true, 5);
  const can_frame k = to_can_frame(f);
  EXPECT_EQ(k.can_id, 0x1FFFFFFFU | CAN_EFF_FLAG);
  const auto back = from_can_frame(k);
  ASSERT_TRUE(back);
  EXPECT_TRUE(back->extended);
  EXPECT_EQ(back->id, 0x1FFFFFFFU);
  EXPECT_TRUE(same_bytes(*back, f));
  CanFrame small = check::data_frame(0x5, true, 0);
  EXPECT_EQ(to_can_frame(small).can_id, 0x5U | CAN_EFF_FLAG) << "a small extended id stays extended";
}

TEST(SocketCanFrame, RemoteFramesCarryTheRtrFlagAndALengthButNoData) {
  for (const bool extended : {false, true}) {
    CanFrame f = check::remote_frame(extended ? 0x18FF0100 : 0x150, extended, 4);
    f.data[0] = 0xAA;  // ignored: a remote frame has no data
    const can_frame k = to_can_frame(f);
    EXPECT_EQ(k.can_id & CAN_RTR_FLAG, CAN_RTR_FLAG);
    EXPECT_EQ((k.can_id & CAN_EFF_FLAG) != 0, extended);
    EXPECT_EQ(k.len, 4);
    EXPECT_EQ(k.data[0], 0);
    can_frame dirty = k;
    dirty.data[2] = 0x55;
    const auto back = from_can_frame(dirty);
    ASSERT_TRUE(back);
    EXPECT_EQ(back->kind, FrameKind::kRemote);
    EXPECT_EQ(back->dlc, 4);
    EXPECT_EQ(back->extended, extended);
    EXPECT_EQ(back->data, (std::array<std::uint8_t, 8>{})) << "data of a remote frame reads as zero";
  }
}

TEST(SocketCanFrame, ErrorFramesKeepSocketCansClassAndData) {
  can_frame k{};
  k.can_id = CAN_ERR_FLAG | CAN_ERR_CRTL | CAN_ERR_CNT;
  k.len = CAN_ERR_DLC;
  k.data[1] = CAN_ERR_CRTL_TX_PASSIVE;
  k.data[6] = 130;
  k.data[7] = 12;
  const auto f = from_can_frame(k);
  ASSERT_TRUE(f);
  EXPECT_EQ(f->kind, FrameKind::kError);
  EXPECT_EQ(f->id, static_cast<std::uint32_t>(CAN_ERR_CRTL | CAN_ERR_CNT));
  EXPECT_FALSE(f->extended);
  EXPECT_EQ(f->dlc, 8);
  EXPECT_EQ(f->data[1], CAN_ERR_CRTL_TX_PASSIVE);
  EXPECT_EQ(f->data[6], 130);
  const can_frame again = to_can_frame(*f);
  EXPECT_EQ(std::memcmp(&again, &k, sizeof k), 0);

  CanFrame ext = *f;
  ext.extended = true;
  EXPECT_EQ(to_can_frame(ext).can_id, CAN_ERR_FLAG | CAN_EFF_FLAG | CAN_ERR_CRTL | CAN_ERR_CNT);
  EXPECT_TRUE(from_can_frame(to_can_frame(ext))->extended) << "the flags map one to one";

  can_frame both{};
  both.can_id = CAN_ERR_FLAG | CAN_RTR_FLAG | CAN_ERR_BUSOFF;
  both.len = 8;
  EXPECT_EQ(from_can_frame(both)->kind, FrameKind::kError);
}

TEST(SocketCanFrame, WhatDoesNotFitIsMaskedOrRefused) {
  can_frame k{};
  k.can_id = 0x1234;  // a standard frame with bits above 11: the wire carries 11
  k.len = 0;
  EXPECT_EQ(from_can_frame(k)->id, 0x234U);
  k.len = 9;
  EXPECT_FALSE(from_can_frame(k)) << "not a classic frame";
  CanFrame f = make_frame(0x1, {});
  f.dlc = 12;
  EXPECT_EQ(to_can_frame(f).len, 8);
  f = make_frame(0x1, {});
  f.id = 0xFFFF;
  EXPECT_EQ(to_can_frame(f).can_id, 0x7FFU);
}

TEST(SocketCanFrame, EveryFrameOfTheCheckRoundTrips) {
  for (const CanFrame& f : check::check_frames()) {
    const auto back = from_can_frame(to_can_frame(f));
    ASSERT_TRUE(back);
    EXPECT_TRUE(same_bytes(*back, f));
    EXPECT_EQ(back->data, f.data);
  }
}

}  // namespace
}  // namespace softgrasp::can
