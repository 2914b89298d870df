#include "softgrasp/canopen/protocol.hpp"

#include <gtest/gtest.h>

namespace softgrasp::canopen {
namespace {

TEST(Protocol, PredefinedConnectionSet) {
  EXPECT_EQ(cob::tpdo(1, 3), 0x183U);
  EXPECT_EQ(cob::tpdo(4, 3), 0x483U);
  EXPECT_EQ(cob::rpdo(1, 0x7F), 0x27FU);
  EXPECT_EQ(cob::rpdo(2, 1), 0x301U);
  EXPECT_EQ(cob::sdo_request(5), 0x605U);
  EXPECT_EQ(cob::sdo_response(5), 0x585U);
  EXPECT_EQ(cob::heartbeat(5), 0x705U);
  EXPECT_EQ(cob::emcy(5), 0x085U);
}

TEST(Protocol, StatuswordDecodesEveryStateOfTable31) {
  EXPECT_EQ(decode_statusword(0x0000), DriveState::kNotReadyToSwitchOn);
  EXPECT_EQ(decode_statusword(0x0250), DriveState::kSwitchOnDisabled);  // + remote, voltage
  EXPECT_EQ(decode_statusword(0x0231), DriveState::kReadyToSwitchOn);
  EXPECT_EQ(decode_statusword(0x0233), DriveState::kSwitchedOn);
  EXPECT_EQ(decode_statusword(0x1637), DriveState::kOperationEnabled);  // + target reached, bit 12
  EXPECT_EQ(decode_statusword(0x0217), DriveState::kQuickStopActive);
  EXPECT_EQ(decode_statusword(0x021F), DriveState::kFaultReactionActive);
  EXPECT_EQ(decode_statusword(0x0218), DriveState::kFault);
  EXPECT_EQ(decode_statusword(0x0238), DriveState::kFault);  // bit 5 is "don't care" in fault
}

TEST(Protocol, AbortCodesHaveTheirSpecificationNames) {
  EXPECT_EQ(to_string(SdoAbort::kObjectDoesNotExist), "object does not exist in the object dictionary");
  EXPECT_EQ(to_string(static_cast<SdoAbort>(0x12345678)), "unknown abort code");
}

}  // namespace
}  // namespace softgrasp::canopen
