#include "softgrasp/can/can_frame.hpp"

#include <algorithm>

#include "softgrasp/can/can_channel.hpp"

namespace softgrasp::can {

CanFrame make_frame(std::uint32_t id, std::initializer_list<std::uint8_t> bytes) noexcept {
  CanFrame frame;
  frame.id = id & CanFrame::kStandardIdMask;
  const std::size_t n = std::min<std::size_t>(bytes.size(), CanFrame::kMaxDataLength);
  std::copy_n(bytes.begin(), n, frame.data.begin());
  frame.dlc = static_cast<std::uint8_t>(n);
  return frame;
}

bool same_bytes(const CanFrame& a, const CanFrame& b) noexcept {
  if (a.id != b.id || a.dlc != b.dlc || a.kind != b.kind || a.extended != b.extended) return false;
  const std::size_t n =
      a.kind == FrameKind::kRemote ? 0U : std::min<std::size_t>(a.dlc, CanFrame::kMaxDataLength);
  return std::equal(a.data.begin(), a.data.begin() + static_cast<std::ptrdiff_t>(n), b.data.begin());
}

bool is_well_formed(const CanFrame& frame) noexcept {
  if (frame.dlc > CanFrame::kMaxDataLength) return false;
  if (frame.kind == FrameKind::kError) return true;
  const std::uint32_t mask = frame.extended ? CanFrame::kExtendedIdMask : CanFrame::kStandardIdMask;
  return (frame.id & ~mask) == 0;
}

std::string_view to_string(IoStatus status) noexcept {
  switch (status) {
    case IoStatus::kOk:
      return "ok";
    case IoStatus::kEmpty:
      return "empty";
    case IoStatus::kTxQueueFull:
      return "transmit queue full";
    case IoStatus::kBusOff:
      return "bus-off";
    case IoStatus::kDown:
      return "interface down";
    case IoStatus::kError:
      return "error";
  }
  return "unknown";
}

std::string_view to_string(BusState state) noexcept {
  switch (state) {
    case BusState::kUnknown:
      return "unknown";
    case BusState::kErrorActive:
      return "error-active";
    case BusState::kErrorWarning:
      return "error-warning";
    case BusState::kErrorPassive:
      return "error-passive";
    case BusState::kBusOff:
      return "bus-off";
    case BusState::kDown:
      return "down";
  }
  return "unknown";
}

}  // namespace softgrasp::can
