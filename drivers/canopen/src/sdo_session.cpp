#include "softgrasp/canopen/sdo_session.hpp"

#include <algorithm>
#include <array>
#include <cstdio>
#include <utility>

#include "little_endian.hpp"
#include "softgrasp/core/error.hpp"

namespace softgrasp::canopen {

namespace {

/// How long one wait on the channel lasts at most, so the timeout is polled. [ns]
constexpr std::int64_t kWaitSliceNs = 1'000'000;

}  // namespace

std::string object_name(std::uint16_t index, std::uint8_t sub) {
  std::array<char, 16> text{};
  std::snprintf(text.data(), text.size(), "0x%04X:%02X", static_cast<unsigned>(index),
                static_cast<unsigned>(sub));
  return text.data();
}

std::string abort_text(SdoAbort code) {
  std::array<char, 16> text{};
  std::snprintf(text.data(), text.size(), "0x%08X ", static_cast<unsigned>(code));
  return std::string(text.data()) + std::string(to_string(code));
}

SdoSession::SdoSession(can::CanChannel& channel, NodeId node, std::int64_t timeout_ns, can::ClockFn clock_fn)
    : channel_(channel), clock_(clock_fn), timeout_ns_(timeout_ns), client_(node, timeout_ns) {
  if (clock_ == nullptr) throw core::InputError("CANopen SDO session: no clock given");
  if (node == 0 || node > kMaxNodeId) {
    throw core::InputError("CANopen SDO session: node id " + std::to_string(node) + " is not in 1..127");
  }
}

void SdoSession::set_other_frame_handler(std::function<void(const can::CanFrame&)> handler) {
  other_ = std::move(handler);
}

void SdoSession::run(const char* what) {
  const std::string subject = "CANopen node " + std::to_string(client_.node()) + ": SDO " + what + " " +
                              object_name(client_.index(), client_.sub_index());
  const std::uint32_t response_id = cob::sdo_response(client_.node());
  can::CanFrame frame;
  for (;;) {
    while (client_.take_request(frame)) {
      const can::IoStatus sent = channel_.send(frame);
      // An abort that does not reach the node changes nothing for us.
      if (sent != can::IoStatus::kOk && client_.busy()) {
        client_.abort(SdoAbort::kGeneralError);
        throw core::SystemError(subject + ": sending on " + std::string(channel_.name()) +
                                " failed: " + std::string(can::to_string(sent)));
      }
    }
    if (!client_.busy()) break;
    const std::int64_t now = clock_();
    const can::IoStatus waited = channel_.wait_readable(now + kWaitSliceNs);
    if (waited != can::IoStatus::kOk && waited != can::IoStatus::kEmpty) {
      throw core::SystemError(subject + ": waiting on " + std::string(channel_.name()) +
                              " failed: " + std::string(can::to_string(waited)));
    }
    while (channel_.receive(frame) == can::IoStatus::kOk) {
      if (frame.kind == can::FrameKind::kData && !frame.extended && frame.id == response_id) {
        client_.on_frame(frame);
        break;  // its answer goes out before the next frame is read
      }
      if (other_) other_(frame);
    }
    client_.poll(clock_());
  }
  switch (client_.status()) {
    case SdoStatus::kDone:
      return;
    case SdoStatus::kAborted:
      if (client_.abort_origin() == SdoAbortOrigin::kServer) {
        throw core::SystemError(subject + " aborted by the node: " + abort_text(client_.abort_code()));
      }
      throw core::SystemError(subject + ": the node's reply broke the protocol (abort " +
                              abort_text(client_.abort_code()) + " sent)");
    case SdoStatus::kTimedOut:
      throw core::SystemError(subject + ": no response within " + std::to_string(timeout_ns_ / 1'000'000) +
                              " ms (abort " + abort_text(SdoAbort::kTimedOut) + " sent)");
    case SdoStatus::kProtocolError:
      throw core::SystemError(subject + ": the node's reply does not answer the request (abort " +
                              abort_text(client_.abort_code()) + " sent)");
    case SdoStatus::kIdle:
    case SdoStatus::kBusy:
      break;
  }
  throw core::SystemError(subject + ": transfer ended " + std::string(to_string(client_.status())));
}

void SdoSession::abandon_unfinished() noexcept {
  // Only after an exception left a transfer open (a throwing frame handler):
  // tell the node, best effort, so both ends start over.
  if (!client_.busy()) return;
  client_.abort(SdoAbort::kGeneralError);
  can::CanFrame frame;
  if (client_.take_request(frame)) (void)channel_.send(frame);
}

std::span<const std::uint8_t> SdoSession::upload(std::uint16_t index, std::uint8_t sub) {
  abandon_unfinished();
  client_.start_upload(index, sub, clock_());
  run("upload of");
  return client_.data();
}

void SdoSession::download(std::uint16_t index, std::uint8_t sub, std::span<const std::uint8_t> bytes) {
  abandon_unfinished();
  if (!client_.start_download(index, sub, bytes, clock_())) {
    throw core::InputError("CANopen node " + std::to_string(client_.node()) + ": SDO download to " +
                           object_name(index, sub) + ": " + std::to_string(bytes.size()) +
                           " bytes, expected 1.." + std::to_string(SdoClient::kMaxBytes));
  }
  run("download to");
}

std::uint32_t SdoSession::read_unsigned(std::uint16_t index, std::uint8_t sub, std::size_t size) {
  const std::span<const std::uint8_t> bytes = upload(index, sub);
  if (bytes.size() != size) {
    throw core::SystemError("CANopen node " + std::to_string(client_.node()) + ": SDO upload of " +
                            object_name(index, sub) + ": " + std::to_string(bytes.size()) +
                            " bytes, expected " + std::to_string(size));
  }
  return detail::load_le(bytes.data(), size);
}

void SdoSession::write_unsigned(std::uint16_t index, std::uint8_t sub, std::uint32_t value,
                                std::size_t size) {
  std::array<std::uint8_t, 4> bytes{};
  detail::store_le(bytes.data(), value, size);
  download(index, sub, std::span<const std::uint8_t>(bytes.data(), size));
}

void SdoSession::write_u8(std::uint16_t index, std::uint8_t sub, std::uint8_t value) {
  write_unsigned(index, sub, value, 1);
}
void SdoSession::write_i8(std::uint16_t index, std::uint8_t sub, std::int8_t value) {
  write_unsigned(index, sub, static_cast<std::uint8_t>(value), 1);
}
void SdoSession::write_u16(std::uint16_t index, std::uint8_t sub, std::uint16_t value) {
  write_unsigned(index, sub, value, 2);
}
void SdoSession::write_u32(std::uint16_t index, std::uint8_t sub, std::uint32_t value) {
  write_unsigned(index, sub, value, 4);
}
void SdoSession::write_i32(std::uint16_t index, std::uint8_t sub, std::int32_t value) {
  write_unsigned(index, sub, static_cast<std::uint32_t>(value), 4);
}
std::uint8_t SdoSession::read_u8(std::uint16_t index, std::uint8_t sub) {
  return static_cast<std::uint8_t>(read_unsigned(index, sub, 1));
}
std::int8_t SdoSession::read_i8(std::uint16_t index, std::uint8_t sub) {
  return static_cast<std::int8_t>(read_unsigned(index, sub, 1));
}
std::uint16_t SdoSession::read_u16(std::uint16_t index, std::uint8_t sub) {
  return static_cast<std::uint16_t>(read_unsigned(index, sub, 2));
}
std::uint32_t SdoSession::read_u32(std::uint16_t index, std::uint8_t sub) {
  return read_unsigned(index, sub, 4);
}
std::int32_t SdoSession::read_i32(std::uint16_t index, std::uint8_t sub) {
  return static_cast<std::int32_t>(read_unsigned(index, sub, 4));
}

}  // namespace softgrasp::canopen
