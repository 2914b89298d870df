#include "softgrasp/can/socketcan_frame.hpp"

#include <algorithm>

namespace softgrasp::can {

can_frame to_can_frame(const CanFrame& frame) noexcept {
  can_frame out{};
  const std::uint8_t length = std::min(frame.dlc, CanFrame::kMaxDataLength);
  canid_t id = frame.extended ? (frame.id & CAN_EFF_MASK) | CAN_EFF_FLAG : frame.id & CAN_SFF_MASK;
  switch (frame.kind) {
    case FrameKind::kData:
      std::copy_n(frame.data.begin(), length, out.data);
      break;
    case FrameKind::kRemote:
      id |= CAN_RTR_FLAG;
      break;
    case FrameKind::kError:
      id = (frame.id & CAN_ERR_MASK) | CAN_ERR_FLAG | (frame.extended ? CAN_EFF_FLAG : 0U);
      std::copy_n(frame.data.begin(), length, out.data);
      break;
  }
  out.can_id = id;
  out.len = length;
  return out;
}

std::optional<CanFrame> from_can_frame(const can_frame& frame) noexcept {
  if (frame.len > CAN_MAX_DLEN) return std::nullopt;
  CanFrame out;
  out.extended = (frame.can_id & CAN_EFF_FLAG) != 0;
  out.dlc = frame.len;
  if ((frame.can_id & CAN_ERR_FLAG) != 0) {
    out.kind = FrameKind::kError;
    out.id = frame.can_id & CAN_ERR_MASK;
  } else {
    out.kind = (frame.can_id & CAN_RTR_FLAG) != 0 ? FrameKind::kRemote : FrameKind::kData;
    out.id = frame.can_id & (out.extended ? CAN_EFF_MASK : CAN_SFF_MASK);
  }
  if (out.kind != FrameKind::kRemote) std::copy_n(frame.data, frame.len, out.data.begin());
  return out;
}

}  // namespace softgrasp::can
