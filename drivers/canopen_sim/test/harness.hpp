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
#include "softgrasp/canopen_sim/simulated_drive.hpp"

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

  /// Empties the receive queue without keeping anything (allocates nothing).
  std::size_t drain() {
    std::size_t n = backlog_.size();
    backlog_.clear();
    can::CanFrame frame;
    while (channel_->receive(frame) == can::IoStatus::kOk) ++n;
    return n;
  }
  /// Every frame received since the last call.
  std::vector<can::CanFrame> take() {
    std::vector<can::CanFrame> frames = std::move(backlog_);
    backlog_.clear();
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
    can::CanFrame request = can::make_frame(canopen::cob::sdo_request(node), bytes);
    request.dlc = 8;
    send(request);
    // Other frames (EMCY, PDOs) stay for the next take().
    std::vector<can::CanFrame> answers;
    for (const auto& f : take()) {
      (f.id == canopen::cob::sdo_response(node) ? answers : backlog_).push_back(f);
    }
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

  /// The cyclic PDO set of the arm driver: RPDO1 = controlword + target
  /// position, TPDO1 = statusword + position actual, TPDO2 = velocity actual +
  /// current actual + error code, all synchronous (type 1); the CiA 301
  /// remapping procedure on each.
  void configure_cyclic_pdos(canopen::NodeId node) {
    const auto map = [&](std::uint16_t comm, std::uint16_t mapping, std::uint32_t cob,
                         std::initializer_list<std::uint32_t> entries) {
      write_ok(node, comm, 1, cob | 0x80000000U, 4);
      write_ok(node, mapping, 0, 0, 1);
      std::uint8_t sub = 1;
      for (const std::uint32_t e : entries) write_ok(node, mapping, sub++, e, 4);
      write_ok(node, mapping, 0, static_cast<std::uint32_t>(entries.size()), 1);
      write_ok(node, comm, 2, 1, 1);
      write_ok(node, comm, 1, cob, 4);
    };
    map(0x1400, 0x1600, 0x200U + node, {0x60400010, 0x607A0020});
    map(0x1800, 0x1A00, 0x180U + node, {0x60410010, 0x60640020});
    map(0x1801, 0x1A01, 0x280U + node, {0x606C0020, 0x60780010, 0x603F0010});
  }
  /// RPDO1 of configure_cyclic_pdos.
  void rpdo1(canopen::NodeId node, std::uint16_t controlword, std::int32_t target) {
    const auto t = static_cast<std::uint32_t>(target);
    send(0x200U + node,
         {lo(controlword), hi(controlword), static_cast<std::uint8_t>(t), static_cast<std::uint8_t>(t >> 8),
          static_cast<std::uint8_t>(t >> 16), static_cast<std::uint8_t>(t >> 24)});
  }
  /// TPDO1 of configure_cyclic_pdos, decoded.
  struct Feedback {
    bool valid = false;
    std::uint16_t statusword = 0;
    std::int32_t position = 0;
  };
  static Feedback decode_tpdo1(const std::vector<can::CanFrame>& frames, canopen::NodeId node) {
    for (const auto& f : frames) {
      if (f.id == 0x180U + node && f.dlc == 6) {
        return {true, static_cast<std::uint16_t>(f.data[0] | f.data[1] << 8),
                static_cast<std::int32_t>(static_cast<std::uint32_t>(f.data[2] | f.data[3] << 8 |
                                                                     f.data[4] << 16 | f.data[5] << 24))};
      }
    }
    return {};
  }
  /// One bus cycle of `period_ms`: SYNC, the drive's TPDOs, then the
  /// master's RPDO1, then time to the next SYNC. Returns TPDO1.
  Feedback cycle(canopen::NodeId node, std::uint16_t controlword, std::int32_t target,
                 double period_ms = 1.0) {
    take();
    sync();
    const Feedback feedback = decode_tpdo1(take(), node);
    rpdo1(node, controlword, target);
    run(period_ms, period_ms);
    return feedback;
  }

  static std::uint32_t abort_code(const can::CanFrame& f) {
    if (f.data[0] != 0x80) return 0;
    return static_cast<std::uint32_t>(f.data[4] | f.data[5] << 8 | f.data[6] << 16 | f.data[7] << 24);
  }
  static std::uint8_t lo(std::uint16_t v) { return static_cast<std::uint8_t>(v & 0xFF); }
  static std::uint8_t hi(std::uint16_t v) { return static_cast<std::uint8_t>(v >> 8); }

 private:
  static can::VirtualBusOptions options() {
    g_now_ns = 0;  // every bus starts its clock at 0 (the bus reads it on construction)
    can::VirtualBusOptions o;
    o.clock = &manual_clock;
    return o;
  }
  can::VirtualBus bus_;
  std::unique_ptr<can::CanChannel> channel_;
  std::vector<can::CanFrame> backlog_;
};

/// A master and one drive (or gripper) on a fresh bus at time 0.
template <typename Drive = SimulatedDrive>
class BusTest : public ::testing::Test {
 protected:
  /// Attaches the drive and lets it boot; the boot-up frame is taken.
  template <typename Config>
  void boot(const Config& config) {
    drive_ = std::make_unique<Drive>(config);
    m_.bus().attach(*drive_);
    m_.run(1);
    m_.take();
  }
  void TearDown() override {
    if (drive_) m_.bus().detach(*drive_);
  }

  Master m_;
  std::unique_ptr<Drive> drive_;
};

/// The bytes of a frame, for exact comparisons with readable failures.
inline std::vector<std::uint8_t> bytes(const can::CanFrame& f) {
  return {f.data.begin(), f.data.begin() + f.dlc};
}

}  // namespace softgrasp::canopen_sim::test
