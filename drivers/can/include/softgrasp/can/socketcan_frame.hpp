#pragma once
// CanFrame <-> SocketCAN's `struct can_frame`, one to one.
//
// The flag bits of can_id are CanFrame's `extended` (CAN_EFF_FLAG) and
// `kind` (CAN_RTR_FLAG: kRemote, CAN_ERR_FLAG: kError); the remaining bits are
// `id`, masked to the frame's format (11 or 29 bits; an error frame's 29
// class bits). `len` is `dlc`; a remote frame's data is zero on both sides.
// This header includes <linux/can.h>: the channel's own header does not.

#include <linux/can.h>

#include <optional>

#include "softgrasp/can/can_frame.hpp"

namespace softgrasp::can {

/// The kernel's frame for `frame` (dlc above 8 is clamped: send() refuses such frames first).
[[nodiscard]] can_frame to_can_frame(const CanFrame& frame) noexcept;

/// The CanFrame for a kernel frame, time_ns 0; nullopt if `len` > 8 (not a
/// classic frame). A can_id with both CAN_ERR_FLAG and CAN_RTR_FLAG (the kernel
/// builds none) is an error frame.
[[nodiscard]] std::optional<CanFrame> from_can_frame(const can_frame& frame) noexcept;

}  // namespace softgrasp::can
