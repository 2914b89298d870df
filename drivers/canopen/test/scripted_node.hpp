#pragma once
// A scripted CANopen device for the master's tests: a virtual-bus node that
// expects an exact sequence of frames from the master and answers each with
// the frames the script gives. A frame that differs from the next expected
// one is recorded (with its bytes) and not answered, so a test sees both
// what the master sent and that it stopped where the script says.

#include <cstdio>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "softgrasp/can/virtual_bus.hpp"

namespace softgrasp::canopen::testing {

inline std::string frame_text(const can::CanFrame& frame) {
  std::string text;
  char part[16];
  std::snprintf(part, sizeof part, "%03X [%u]", static_cast<unsigned>(frame.id),
                static_cast<unsigned>(frame.dlc));
  text += part;
  for (int i = 0; i < frame.dlc; ++i) {
    std::snprintf(part, sizeof part, " %02X", static_cast<unsigned>(frame.data[static_cast<std::size_t>(i)]));
    text += part;
  }
  return text;
}

class ScriptedNode final : public can::VirtualNode {
 public:
  /// When the master sends `request`, the node answers `replies` (in order).
  void expect(const can::CanFrame& request, std::vector<can::CanFrame> replies = {}) {
    script_.push_back({request, std::move(replies)});
  }
  /// Frames with this id are neither checked nor answered (e.g. SYNC, RPDOs).
  void ignore(std::uint32_t id) { ignored_.insert(id); }

  void on_frame(const can::CanFrame& frame, can::Transmitter& tx) noexcept override {
    if (ignored_.contains(frame.id)) return;
    received_.push_back(frame_text(frame));
    if (next_ >= script_.size()) {
      mismatches_.push_back("unexpected " + frame_text(frame) + " after the script's end");
      return;
    }
    const Step& step = script_[next_];
    if (!can::same_bytes(frame, step.request)) {
      mismatches_.push_back("step " + std::to_string(next_) + ": expected " + frame_text(step.request) +
                            ", got " + frame_text(frame));
      return;
    }
    ++next_;
    for (const can::CanFrame& reply : step.replies) tx.send(reply);
  }
  void on_time(can::Transmitter& /*tx*/) noexcept override {}

  [[nodiscard]] bool finished() const { return next_ == script_.size(); }
  [[nodiscard]] std::size_t step() const { return next_; }
  [[nodiscard]] const std::vector<std::string>& mismatches() const { return mismatches_; }
  [[nodiscard]] const std::vector<std::string>& received() const { return received_; }

 private:
  struct Step {
    can::CanFrame request;
    std::vector<can::CanFrame> replies;
  };
  std::vector<Step> script_;
  std::size_t next_ = 0;
  std::set<std::uint32_t> ignored_;
  std::vector<std::string> mismatches_;
  std::vector<std::string> received_;
};

/// Each reading advances time by 1 ms, so a blocking setup call waiting on
/// a silent node reaches its timeout without sleeping.
inline std::int64_t g_ticking_now_ns = 0;
inline std::int64_t ticking_clock() noexcept { return g_ticking_now_ns += 1'000'000; }

/// A virtual bus on the ticking clock with a ScriptedNode and the master's channel.
struct ScriptedBus {
  ScriptedBus() : bus(options()), channel(bus.open_channel("master")) { bus.attach(node); }
  ~ScriptedBus() { bus.detach(node); }
  ScriptedBus(const ScriptedBus&) = delete;
  ScriptedBus& operator=(const ScriptedBus&) = delete;
  static can::VirtualBusOptions options() {
    can::VirtualBusOptions o;
    o.clock = &ticking_clock;
    return o;
  }
  ScriptedNode node;
  can::VirtualBus bus;
  std::unique_ptr<can::CanChannel> channel;
};

/// An expedited download request of `size` bytes (1..4) from the master.
inline can::CanFrame download_request(std::uint8_t id, std::uint16_t index, std::uint8_t sub,
                                      std::uint32_t value, std::size_t size) {
  can::CanFrame request = can::make_frame(0x600U + id, {0, 0, 0, 0, 0, 0, 0, 0});
  request.data[0] = static_cast<std::uint8_t>(0x23 | ((4 - size) << 2));
  request.data[1] = static_cast<std::uint8_t>(index);
  request.data[2] = static_cast<std::uint8_t>(index >> 8);
  request.data[3] = sub;
  for (std::size_t i = 0; i < size; ++i) request.data[4 + i] = static_cast<std::uint8_t>(value >> (8 * i));
  return request;
}

/// The request and the confirmation of an expedited download of `size` bytes.
inline void expect_download(ScriptedNode& node, std::uint8_t id, std::uint16_t index, std::uint8_t sub,
                            std::uint32_t value, std::size_t size) {
  const can::CanFrame request = download_request(id, index, sub, value, size);
  can::CanFrame reply =
      can::make_frame(0x580U + id, {0x60, request.data[1], request.data[2], sub, 0, 0, 0, 0});
  node.expect(request, {reply});
}

/// The request and the expedited response of an upload of `size` bytes.
inline void expect_upload(ScriptedNode& node, std::uint8_t id, std::uint16_t index, std::uint8_t sub,
                          std::uint32_t value, std::size_t size) {
  const auto lo = static_cast<std::uint8_t>(index);
  const auto hi = static_cast<std::uint8_t>(index >> 8);
  can::CanFrame reply = can::make_frame(0x580U + id, {0, lo, hi, sub, 0, 0, 0, 0});
  reply.data[0] = static_cast<std::uint8_t>(0x43 | ((4 - size) << 2));
  for (std::size_t i = 0; i < size; ++i) reply.data[4 + i] = static_cast<std::uint8_t>(value >> (8 * i));
  node.expect(can::make_frame(0x600U + id, {0x40, lo, hi, sub, 0, 0, 0, 0}), {reply});
}

/// A download request of `size` bytes that the node answers with abort `code`.
inline void expect_download_aborted(ScriptedNode& node, std::uint8_t id, std::uint16_t index,
                                    std::uint8_t sub, std::uint32_t value, std::size_t size,
                                    std::uint32_t code) {
  const can::CanFrame request = download_request(id, index, sub, value, size);
  can::CanFrame reply =
      can::make_frame(0x580U + id, {0x80, request.data[1], request.data[2], sub, 0, 0, 0, 0});
  for (std::size_t i = 0; i < 4; ++i) reply.data[4 + i] = static_cast<std::uint8_t>(code >> (8 * i));
  node.expect(request, {reply});
}

/// The CiA 301 mapping procedure of one PDO, download by download.
inline void expect_pdo(ScriptedNode& node, std::uint8_t id, std::uint16_t communication,
                       std::uint16_t mapping, std::uint32_t cob_id,
                       std::initializer_list<std::uint32_t> entries) {
  expect_download(node, id, communication, 1, cob_id | 0x80000000U, 4);
  expect_download(node, id, mapping, 0, 0, 1);
  std::uint8_t sub = 1;
  for (std::uint32_t entry : entries) expect_download(node, id, mapping, sub++, entry, 4);
  expect_download(node, id, mapping, 0, static_cast<std::uint32_t>(entries.size()), 1);
  expect_download(node, id, communication, 2, 1, 1);
  expect_download(node, id, communication, 1, cob_id, 4);
}

/// The arm's mapping: RPDO1 = 0x6040 + 0x607A, TPDO1 = 0x6041 + 0x6064, TPDO2 = 0x606C.
inline void expect_arm_pdos(ScriptedNode& node, std::uint8_t id) {
  expect_pdo(node, id, 0x1400, 0x1600, 0x200U + id, {0x60400010U, 0x607A0020U});
  expect_pdo(node, id, 0x1800, 0x1A00, 0x180U + id, {0x60410010U, 0x60640020U});
  expect_pdo(node, id, 0x1801, 0x1A01, 0x280U + id, {0x606C0020U});
}

}  // namespace softgrasp::canopen::testing
