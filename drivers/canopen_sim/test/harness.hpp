#pragma once
// A scripted CANopen master for the simulated drives' tests: a channel on a
// VirtualBus with a manual clock, and the raw frames a master sends, so every
// assertion is on the exact bytes on the bus.

#include <gtest/gtest.h>

#include <cstdint>
#include <initializer_list>
#include <memory>
#include <vector>

#include "softgrasp/can/virtual_bus.hpp"
#include "softgrasp/canopen/protocol.hpp"

namespace softgrasp::canopen_sim::test {

inline std::int64_t g_now_ns = 0;
inline std::int64_t manual_clock() noexcept { return g_now_ns; }

class Master {
 public:
  static constexpr std::int64_t kMs = 1'000'000;

  Master() : bus_(options()), channel_(bus_.open_channel("master")) {}

  can::VirtualBus& bus() { return bus_; }

  /// Moves the clock by `ms` in steps of `step_ms`, letting the bus deliver each instant.
  void run(double ms, double step_ms = 1.0) {
    const auto end = g_now_ns + static_cast<std::int64_t>(ms * kMs);
    const auto step = static_cast<std::int64_t>(step_ms * kMs);
    while (g_now_ns < end) {
      g_now_ns = std::min(end, g_now_ns + step);
      bus_.advance();
    }
  }

  void send(const can::CanFrame& frame) { ASSERT_EQ(channel_->send(frame), can::IoStatus::kOk); }
  void send(std::uint32_t id, std::initializer_list<std::uint8_t> bytes) { send(can::make_frame(id, bytes)); }

  /// Every frame received since the last call.
  std::vector<can::CanFrame> take() {
    std::vector<can::CanFrame> frames;
    can::CanFrame frame;
    while (channel_->receive(frame) == can::IoStatus::kOk) frames.push_back(frame);
    return frames;
  }
  /// The frames with identifier `id` received since the last take (others are dropped).
  std::vector<can::CanFrame> take(std::uint32_t id) {
    std::vector<can::CanFrame> out;
    for (const auto& f : take()) {
      if (f.id == id) out.push_back(f);
    }
    return out;
  }

  void nmt(canopen::NmtCommand command, canopen::NodeId node) {
    send(canopen::cob::kNmt, {static_cast<std::uint8_t>(command), node});
  }
  void sync() { send(canopen::cob::kSync, {}); }

  /// One SDO request (8 bytes) and its single answer.
  can::CanFrame sdo(canopen::NodeId node, std::initializer_list<std::uint8_t> bytes) {
    take();
    can::CanFrame request = can::make_frame(canopen::cob::sdo_request(node), bytes);
    request.dlc = 8;
    send(request);
    const auto answers = take(canopen::cob::sdo_response(node));
    EXPECT_EQ(answers.size(), 1U);
    return answers.empty() ? can::CanFrame{} : answers.front();
  }

  /// Expedited download of `size` bytes of `value`; returns the answer's first 8 bytes.
  can::CanFrame write(canopen::NodeId node, std::uint16_t index, std::uint8_t sub, std::uint32_t value,
                      int size) {
    const auto command = static_cast<std::uint8_t>(0x23 | ((4 - size) << 2));
    return sdo(node, {command, lo(index), hi(index), sub, static_cast<std::uint8_t>(value),
                      static_cast<std::uint8_t>(value >> 8), static_cast<std::uint8_t>(value >> 16),
                      static_cast<std::uint8_t>(value >> 24)});
  }
  /// A write the drive must confirm.
  void write_ok(canopen::NodeId node, std::uint16_t index, std::uint8_t sub, std::uint32_t value, int size) {
    const auto answer = write(node, index, sub, value, size);
    EXPECT_EQ(answer.data[0], 0x60) << std::hex << "write of " << index << " sub " << int{sub}
                                    << " answered with abort " << abort_code(answer);
  }
  /// Expedited upload: the answer frame.
  can::CanFrame read(canopen::NodeId node, std::uint16_t index, std::uint8_t sub) {
    return sdo(node, {0x40, lo(index), hi(index), sub, 0, 0, 0, 0});
  }
  /// The value of an expedited upload (0 and a failure if it was not one).
  std::uint32_t read_value(canopen::NodeId node, std::uint16_t index, std::uint8_t sub) {
    const auto answer = read(node, index, sub);
    EXPECT_EQ(answer.data[0] & 0xF3, 0x43) << std::hex << "abort " << abort_code(answer);
    return static_cast<std::uint32_t>(answer.data[4] | answer.data[5] << 8 | answer.data[6] << 16 |
                                      answer.data[7] << 24);
  }

  static std::uint32_t abort_code(const can::CanFrame& f) {
    if (f.data[0] != 0x80) return 0;
    return static_cast<std::uint32_t>(f.data[4] | f.data[5] << 8 | f.data[6] << 16 | f.data[7] << 24);
  }
  static std::uint8_t lo(std::uint16_t v) { return static_cast<std::uint8_t>(v & 0xFF); }
  static std::uint8_t hi(std::uint16_t v) { return static_cast<std::uint8_t>(v >> 8); }

 private:
  static can::VirtualBusOptions options() {
    can::VirtualBusOptions o;
    o.clock = &manual_clock;
    return o;
  }
  can::VirtualBus bus_;
  std::unique_ptr<can::CanChannel> channel_;
};

/// The bytes of a frame, for exact comparisons with readable failures.
inline std::vector<std::uint8_t> bytes(const can::CanFrame& f) {
  return {f.data.begin(), f.data.begin() + f.dlc};
}

}  // namespace softgrasp::canopen_sim::test
