#include "softgrasp/can/can_link.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <linux/can/netlink.h>

#include "softgrasp/core/error.hpp"

namespace softgrasp::can {
namespace {

TEST(CanLink, NetlinkStatesMapToBusStates) {
  EXPECT_EQ(bus_state_from_netlink(CAN_STATE_ERROR_ACTIVE), BusState::kErrorActive);
  EXPECT_EQ(bus_state_from_netlink(CAN_STATE_ERROR_WARNING), BusState::kErrorWarning);
  EXPECT_EQ(bus_state_from_netlink(CAN_STATE_ERROR_PASSIVE), BusState::kErrorPassive);
  EXPECT_EQ(bus_state_from_netlink(CAN_STATE_BUS_OFF), BusState::kBusOff);
  EXPECT_EQ(bus_state_from_netlink(CAN_STATE_STOPPED), BusState::kDown);
  EXPECT_EQ(bus_state_from_netlink(CAN_STATE_SLEEPING), BusState::kDown);
  EXPECT_EQ(bus_state_from_netlink(CAN_STATE_MAX), BusState::kUnknown);
  EXPECT_EQ(bus_state_from_netlink(-1), BusState::kUnknown);
}

TEST(CanLink, OpeningChecksTheName) {
  EXPECT_THROW((void)open_socketcan_link(""), core::InputError);
  EXPECT_THROW((void)open_socketcan_link("a/b"), core::InputError);
  EXPECT_THROW((void)open_socketcan_link("sixteen-chars-xx"), core::InputError);
  EXPECT_EQ(open_socketcan_link("can0")->name(), "can0");
}

TEST(CanLink, AnInterfaceWithoutACanControllerFailsWithAnErrno) {
  // lo exists everywhere and has no CAN netlink attributes; the calls must
  // fail cleanly (an errno, no exception, no crash), as on vcan0.
  auto link = open_socketcan_link("lo");
  const auto state = link->state();
  EXPECT_FALSE(state.has_value());
  if (!state) {
    EXPECT_GT(state.error(), 0);
  }
  const auto counters = link->error_counters();
  EXPECT_FALSE(counters.has_value());
  EXPECT_NE(link->restart(), 0);
}

}  // namespace
}  // namespace softgrasp::can
