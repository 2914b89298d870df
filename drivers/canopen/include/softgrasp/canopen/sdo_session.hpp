#pragma once
// Blocking SDO transfers over a CanChannel, for setup (boot, configuration,
// read-back): each call runs one SdoClient transfer to its end, sending the
// requests, waiting on the channel and polling the timeout, and throws when
// it does not end kDone.
//
// Errors (setup only): core::SystemError, with a message naming the node,
// the object and why, e.g.
//   "CANopen node 3: SDO download to 0x6060:00 aborted by the node: 0x06090030 value range of parameter
//   exceeded" "CANopen node 3: SDO upload of 0x1000:00: no response within 100 ms (abort 0x05040000 sent)"
// A reply of another length than the typed helper expects is a SystemError
// as well (the node's object is not of the type CiA 301/402 gives it).
//
// Frames of other services that arrive during a transfer are handed to the
// `other` callback if one is set (the boot sequence keeps heartbeats and
// EMCY frames that way), else dropped. Not for the cycle: this blocks.

#include <cstdint>
#include <functional>
#include <span>
#include <string>

#include "softgrasp/can/can_channel.hpp"
#include "softgrasp/can/virtual_bus.hpp"
#include "softgrasp/canopen/sdo_client.hpp"

namespace softgrasp::canopen {

class SdoSession {
 public:
  /// `timeout_ns`: per response [ns]; `clock`: the channel's clock
  /// (can::monotonic_now_ns, or the virtual bus's).
  SdoSession(can::CanChannel& channel, NodeId node, std::int64_t timeout_ns,
             can::ClockFn clock_fn = &can::monotonic_now_ns);

  /// Frames that are not this server's SDO responses (setup only: allocates).
  void set_other_frame_handler(std::function<void(const can::CanFrame&)> handler);

  /// Reads index:sub; the bytes stay valid until the next transfer.
  std::span<const std::uint8_t> upload(std::uint16_t index, std::uint8_t sub);
  void download(std::uint16_t index, std::uint8_t sub, std::span<const std::uint8_t> bytes);

  void write_u8(std::uint16_t index, std::uint8_t sub, std::uint8_t value);
  void write_i8(std::uint16_t index, std::uint8_t sub, std::int8_t value);
  void write_u16(std::uint16_t index, std::uint8_t sub, std::uint16_t value);
  void write_u32(std::uint16_t index, std::uint8_t sub, std::uint32_t value);
  void write_i32(std::uint16_t index, std::uint8_t sub, std::int32_t value);
  [[nodiscard]] std::uint8_t read_u8(std::uint16_t index, std::uint8_t sub);
  [[nodiscard]] std::int8_t read_i8(std::uint16_t index, std::uint8_t sub);
  [[nodiscard]] std::uint16_t read_u16(std::uint16_t index, std::uint8_t sub);
  [[nodiscard]] std::uint32_t read_u32(std::uint16_t index, std::uint8_t sub);
  [[nodiscard]] std::int32_t read_i32(std::uint16_t index, std::uint8_t sub);

  [[nodiscard]] NodeId node() const noexcept { return client_.node(); }
  [[nodiscard]] can::ClockFn clock() const noexcept { return clock_; }
  [[nodiscard]] can::CanChannel& channel() noexcept { return channel_; }

 private:
  void run(const char* what);
  void abandon_unfinished() noexcept;
  std::uint32_t read_unsigned(std::uint16_t index, std::uint8_t sub, std::size_t size);
  void write_unsigned(std::uint16_t index, std::uint8_t sub, std::uint32_t value, std::size_t size);

  can::CanChannel& channel_;
  can::ClockFn clock_;
  std::int64_t timeout_ns_;
  SdoClient client_;
  std::function<void(const can::CanFrame&)> other_;
};

/// "0x6060:00".
[[nodiscard]] std::string object_name(std::uint16_t index, std::uint8_t sub);
/// "0x06090030 value range of parameter exceeded".
[[nodiscard]] std::string abort_text(SdoAbort code);

}  // namespace softgrasp::canopen
