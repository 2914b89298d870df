#pragma once
// Network management: NMT commands (CiA 301 §7.2.8.3.1) and the heartbeat
// consumer (§7.2.8.3.2.2).
//
// Heartbeat consumer, per node: the expected producer period (the node's
// 0x1017, written at boot), the last heartbeat's time and NMT state.
//  - Loss: a node is lost when no heartbeat arrived for longer than
//    loss_factor × period (1.5 by default: a heartbeat may be late by half a
//    period, from bus load or the producer's own jitter, before the node
//    counts as gone; CiA 301 leaves the consumer time to the integrator and
//    a consumer time of 1.5-2 × the producer time is the usual choice).
//    Watching starts the clock, so a node that never sends is lost too.
//    A heartbeat after a loss is kRecovered.
//  - Reset: a boot-up frame (state 0x00) from a node whose state was known
//    means it reset on its own (power cycle, watchdog, brown-out): kReset.
//    After expect_boot() (the master itself sent the reset) the next
//    boot-up is kBootUp instead.
//
// Real-time contract: on_frame and poll never allocate, never throw (the
// table is fixed: one entry per node id).

#include <array>
#include <bitset>
#include <cstdint>
#include <string_view>

#include "softgrasp/can/can_frame.hpp"
#include "softgrasp/canopen/protocol.hpp"

namespace softgrasp::canopen {

/// The NMT command frame: id 0x000, [command, node] (node 0: all nodes).
[[nodiscard]] can::CanFrame make_nmt(NmtCommand command, NodeId node) noexcept;

[[nodiscard]] std::string_view to_string(NmtState state) noexcept;

enum class NodeLiveness : std::uint8_t {
  kUnwatched = 0,  ///< no period expected
  kWaiting,        ///< watched, no heartbeat yet
  kAlive,
  kLost,
};

enum class HeartbeatEvent : std::uint8_t {
  kNone = 0,      ///< a heartbeat in the same state (or not a heartbeat frame)
  kBootUp,        ///< the boot-up frame the master waited for
  kReset,         ///< a boot-up frame nobody asked for: the node reset
  kStateChanged,  ///< another NMT state than the last heartbeat's
  kRecovered,     ///< a heartbeat from a node that was lost
};

[[nodiscard]] std::string_view to_string(HeartbeatEvent event) noexcept;

struct HeartbeatStatus {
  NodeLiveness liveness = NodeLiveness::kUnwatched;
  bool state_known = false;
  NmtState state = NmtState::kBootUp;  ///< the last heartbeat's (valid when state_known)
  std::int64_t last_ns = 0;            ///< time of the last heartbeat (or of watch()) [ns]
  std::int64_t period_ns = 0;          ///< expected producer period, 0: not watched [ns]
  std::uint32_t resets = 0;            ///< kReset events so far
  std::uint32_t losses = 0;            ///< times the node was lost
  bool boot_expected = false;
};

class HeartbeatConsumer {
 public:
  using NodeSet = std::bitset<kMaxNodeId + 1>;

  /// `loss_factor`: a node is lost after loss_factor × its period without a heartbeat.
  explicit HeartbeatConsumer(double loss_factor = 1.5) noexcept;

  /// Expects heartbeats from `node` every `period_ns` from `now_ns` on. [ns]
  void watch(NodeId node, std::int64_t period_ns, std::int64_t now_ns) noexcept;
  void unwatch(NodeId node) noexcept;
  /// The master reset the node: its next boot-up frame is kBootUp, not kReset.
  void expect_boot(NodeId node) noexcept;

  /// Heartbeat frames (0x701..0x77F) update their node; other frames are kNone.
  /// The heartbeat's time is the frame's receive stamp (both CAN backends
  /// set it), or the last poll's time if the frame has none.
  HeartbeatEvent on_frame(const can::CanFrame& frame) noexcept;
  /// Marks nodes whose heartbeat is overdue as lost; returns the newly lost ones.
  NodeSet poll(std::int64_t now_ns) noexcept;

  [[nodiscard]] const HeartbeatStatus& status(NodeId node) const noexcept;
  [[nodiscard]] double loss_factor() const noexcept { return loss_factor_; }

 private:
  double loss_factor_;
  std::int64_t last_poll_ns_ = 0;
  std::array<HeartbeatStatus, kMaxNodeId + 1> nodes_{};
};

}  // namespace softgrasp::canopen
