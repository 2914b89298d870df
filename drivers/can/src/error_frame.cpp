#include "softgrasp/can/error_frame.hpp"

#include <linux/can.h>
#include <linux/can/error.h>

namespace softgrasp::can {

static_assert(error_class::kTxTimeout == CAN_ERR_TX_TIMEOUT);
static_assert(error_class::kLostArbitration == CAN_ERR_LOSTARB);
static_assert(error_class::kController == CAN_ERR_CRTL);
static_assert(error_class::kProtocol == CAN_ERR_PROT);
static_assert(error_class::kTransceiver == CAN_ERR_TRX);
static_assert(error_class::kNoAck == CAN_ERR_ACK);
static_assert(error_class::kBusOff == CAN_ERR_BUSOFF);
static_assert(error_class::kBusError == CAN_ERR_BUSERROR);
static_assert(error_class::kRestarted == CAN_ERR_RESTARTED);
static_assert(error_class::kCounters == CAN_ERR_CNT);
static_assert(error_class::kAll == CAN_ERR_MASK);
static_assert(controller_error::kRxOverflow == CAN_ERR_CRTL_RX_OVERFLOW);
static_assert(controller_error::kTxOverflow == CAN_ERR_CRTL_TX_OVERFLOW);
static_assert(controller_error::kRxWarning == CAN_ERR_CRTL_RX_WARNING);
static_assert(controller_error::kTxWarning == CAN_ERR_CRTL_TX_WARNING);
static_assert(controller_error::kRxPassive == CAN_ERR_CRTL_RX_PASSIVE);
static_assert(controller_error::kTxPassive == CAN_ERR_CRTL_TX_PASSIVE);
static_assert(controller_error::kActive == CAN_ERR_CRTL_ACTIVE);

BusState bus_state_after(const CanFrame& frame, BusState before) noexcept {
  if (frame.kind != FrameKind::kError) return before;
  BusState state = before;
  if ((frame.id & error_class::kRestarted) != 0) state = BusState::kErrorActive;
  if ((frame.id & error_class::kController) != 0 && frame.dlc > 1) {
    const std::uint8_t detail = frame.data[1];
    if ((detail & (controller_error::kRxPassive | controller_error::kTxPassive)) != 0) {
      state = BusState::kErrorPassive;
    } else if ((detail & (controller_error::kRxWarning | controller_error::kTxWarning)) != 0) {
      state = BusState::kErrorWarning;
    } else if ((detail & controller_error::kActive) != 0) {
      state = BusState::kErrorActive;
    }
  }
  if ((frame.id & error_class::kBusOff) != 0) state = BusState::kBusOff;
  return state;
}

CanFrame make_error_frame(std::uint32_t classes, std::uint8_t controller) noexcept {
  CanFrame frame;
  frame.kind = FrameKind::kError;
  frame.id = classes & error_class::kAll;
  frame.dlc = CAN_ERR_DLC;
  frame.data[1] = controller;
  return frame;
}

}  // namespace softgrasp::can
