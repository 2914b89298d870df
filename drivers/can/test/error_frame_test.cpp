#include "softgrasp/can/error_frame.hpp"

#include <gtest/gtest.h>

namespace softgrasp::can {
namespace {

BusState after(std::uint32_t classes, std::uint8_t controller, BusState before) {
  return bus_state_after(make_error_frame(classes, controller), before);
}

TEST(ErrorFrame, ControllerProblemsGiveTheStateTheyAnnounce) {
  using namespace controller_error;
  EXPECT_EQ(after(error_class::kController, kTxWarning, BusState::kErrorActive), BusState::kErrorWarning);
  EXPECT_EQ(after(error_class::kController, kRxWarning, BusState::kUnknown), BusState::kErrorWarning);
  EXPECT_EQ(after(error_class::kController, kTxPassive, BusState::kErrorWarning), BusState::kErrorPassive);
  EXPECT_EQ(after(error_class::kController, kRxPassive, BusState::kErrorActive), BusState::kErrorPassive);
  EXPECT_EQ(after(error_class::kController, kRxWarning | kTxPassive, BusState::kErrorActive),
            BusState::kErrorPassive)
      << "the worse of the two directions";
  EXPECT_EQ(after(error_class::kController, kTxWarning, BusState::kErrorPassive), BusState::kErrorWarning)
      << "the kernel reports a drop to a lower state with the new state's bits";
  EXPECT_EQ(after(error_class::kController, kActive, BusState::kErrorPassive), BusState::kErrorActive);
  EXPECT_EQ(after(error_class::kController, kRxOverflow, BusState::kErrorWarning), BusState::kErrorWarning);
  EXPECT_EQ(after(error_class::kController, kTxOverflow, BusState::kUnknown), BusState::kUnknown);
}

TEST(ErrorFrame, BusOffAndRestart) {
  EXPECT_EQ(after(error_class::kBusOff, 0, BusState::kErrorPassive), BusState::kBusOff);
  EXPECT_EQ(after(error_class::kBusOff | error_class::kController, controller_error::kActive,
                  BusState::kErrorActive),
            BusState::kBusOff)
      << "bus-off wins";
  EXPECT_EQ(after(error_class::kRestarted, 0, BusState::kBusOff), BusState::kErrorActive);
  EXPECT_EQ(after(error_class::kRestarted | error_class::kController, controller_error::kTxWarning,
                  BusState::kBusOff),
            BusState::kErrorWarning)
      << "a restart that lands in error-warning";
}

TEST(ErrorFrame, FramesThatAnnounceNoStateChangeNothing) {
  for (const std::uint32_t c :
       {error_class::kTxTimeout, error_class::kLostArbitration, error_class::kProtocol,
        error_class::kTransceiver, error_class::kNoAck, error_class::kBusError, error_class::kCounters}) {
    EXPECT_EQ(after(c, 0xFF, BusState::kErrorWarning), BusState::kErrorWarning) << c;
  }
  CanFrame short_frame = make_error_frame(error_class::kController, controller_error::kTxPassive);
  short_frame.dlc = 1;
  EXPECT_EQ(bus_state_after(short_frame, BusState::kErrorActive), BusState::kErrorActive)
      << "no data[1]: no detail";
  CanFrame data = make_frame(error_class::kBusOff, {0, 0});
  EXPECT_EQ(bus_state_after(data, BusState::kErrorActive), BusState::kErrorActive)
      << "a data frame with that id";
}

TEST(ErrorFrame, MakeErrorFrameHasTheKernelsLayout) {
  const CanFrame f = make_error_frame(error_class::kController, controller_error::kRxPassive);
  EXPECT_EQ(f.kind, FrameKind::kError);
  EXPECT_EQ(f.id, error_class::kController);
  EXPECT_EQ(f.dlc, 8);
  EXPECT_EQ(f.data[1], controller_error::kRxPassive);
  EXPECT_FALSE(f.extended);
  EXPECT_TRUE(is_well_formed(f));
}

}  // namespace
}  // namespace softgrasp::can
