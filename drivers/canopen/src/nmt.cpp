#include "softgrasp/canopen/nmt.hpp"

namespace softgrasp::canopen {

can::CanFrame make_nmt(NmtCommand command, NodeId node) noexcept {
  return can::make_frame(cob::kNmt, {static_cast<std::uint8_t>(command), node});
}

std::string_view to_string(NmtState state) noexcept {
  switch (state) {
    case NmtState::kBootUp:
      return "boot-up";
    case NmtState::kStopped:
      return "stopped";
    case NmtState::kOperational:
      return "operational";
    case NmtState::kPreOperational:
      return "pre-operational";
  }
  return "unknown NMT state";
}

std::string_view to_string(HeartbeatEvent event) noexcept {
  switch (event) {
    case HeartbeatEvent::kNone:
      return "none";
    case HeartbeatEvent::kBootUp:
      return "boot-up";
    case HeartbeatEvent::kReset:
      return "node reset";
    case HeartbeatEvent::kStateChanged:
      return "state changed";
    case HeartbeatEvent::kRecovered:
      return "recovered";
  }
  return "unknown";
}

HeartbeatConsumer::HeartbeatConsumer(double loss_factor) noexcept : loss_factor_(loss_factor) {}

void HeartbeatConsumer::watch(NodeId node, std::int64_t period_ns, std::int64_t now_ns) noexcept {
  if (node == 0 || node > kMaxNodeId) return;
  HeartbeatStatus& entry = nodes_[node];
  entry.period_ns = period_ns;
  entry.last_ns = now_ns;
  entry.liveness = period_ns > 0 ? NodeLiveness::kWaiting : NodeLiveness::kUnwatched;
}

void HeartbeatConsumer::unwatch(NodeId node) noexcept {
  if (node == 0 || node > kMaxNodeId) return;
  nodes_[node].period_ns = 0;
  nodes_[node].liveness = NodeLiveness::kUnwatched;
}

void HeartbeatConsumer::expect_boot(NodeId node) noexcept {
  if (node == 0 || node > kMaxNodeId) return;
  nodes_[node].boot_expected = true;
}

HeartbeatEvent HeartbeatConsumer::on_frame(const can::CanFrame& frame) noexcept {
  if (frame.kind != can::FrameKind::kData || frame.extended || frame.dlc < 1) return HeartbeatEvent::kNone;
  if (frame.id <= cob::kHeartbeatBase || frame.id > cob::kHeartbeatBase + kMaxNodeId)
    return HeartbeatEvent::kNone;
  HeartbeatStatus& entry = nodes_[frame.id - cob::kHeartbeatBase];
  // Bit 7 is node guarding's toggle; a heartbeat keeps it 0.
  const auto state = static_cast<NmtState>(frame.data[0] & 0x7FU);
  HeartbeatEvent event = HeartbeatEvent::kNone;
  if (state == NmtState::kBootUp) {
    if (entry.boot_expected || !entry.state_known) {
      event = HeartbeatEvent::kBootUp;
    } else {
      event = HeartbeatEvent::kReset;
      ++entry.resets;
    }
    entry.boot_expected = false;
  } else if (entry.liveness == NodeLiveness::kLost) {
    event = HeartbeatEvent::kRecovered;
  } else if (entry.state_known && entry.state != state) {
    event = HeartbeatEvent::kStateChanged;
  }
  entry.state = state;
  entry.state_known = true;
  entry.last_ns = frame.time_ns != 0 ? frame.time_ns : last_poll_ns_;
  if (entry.period_ns > 0) entry.liveness = NodeLiveness::kAlive;
  return event;
}

HeartbeatConsumer::NodeSet HeartbeatConsumer::poll(std::int64_t now_ns) noexcept {
  NodeSet lost;
  last_poll_ns_ = now_ns;
  for (std::size_t node = 1; node <= kMaxNodeId; ++node) {
    HeartbeatStatus& entry = nodes_[node];
    if (entry.period_ns <= 0 || entry.liveness == NodeLiveness::kLost) continue;
    const auto limit = static_cast<std::int64_t>(loss_factor_ * static_cast<double>(entry.period_ns));
    if (now_ns - entry.last_ns > limit) {
      entry.liveness = NodeLiveness::kLost;
      ++entry.losses;
      lost.set(node);
    }
  }
  return lost;
}

const HeartbeatStatus& HeartbeatConsumer::status(NodeId node) const noexcept {
  return nodes_[node <= kMaxNodeId ? node : 0];
}

}  // namespace softgrasp::canopen
