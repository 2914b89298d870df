#include "softgrasp/canopen/master.hpp"

#include <string>

#include "softgrasp/core/error.hpp"

namespace softgrasp::canopen {

namespace {

constexpr std::uint8_t kNoIndex = 0xFF;

}  // namespace

can::CanFrame make_sync() noexcept {
  can::CanFrame frame;
  frame.id = cob::kSync;
  frame.dlc = 0;
  return frame;
}

Master::Master(std::span<const NodeConfig> nodes, std::int64_t now_ns, double heartbeat_loss_factor)
    : heartbeats_(heartbeat_loss_factor) {
  if (nodes.empty() || nodes.size() > kMaxNodes) {
    throw core::InputError("CANopen master: " + std::to_string(nodes.size()) + " nodes, expected 1.." +
                           std::to_string(kMaxNodes));
  }
  index_of_.fill(kNoIndex);
  for (const NodeConfig& config : nodes) {
    if (config.node == 0 || config.node > kMaxNodeId) {
      throw core::InputError("CANopen master: node id " + std::to_string(config.node) + " is not in 1..127");
    }
    if (index_of_[config.node] != kNoIndex) {
      throw core::InputError("CANopen master: node id " + std::to_string(config.node) + " appears twice");
    }
    index_of_[config.node] = static_cast<std::uint8_t>(count_);
    Node& node = nodes_[count_++];
    node.status.node = config.node;
    node.drive = Cia402Drive(config.drive);
    if (config.mode != OperationMode::kCyclicSynchronousPosition &&
        config.mode != OperationMode::kProfilePosition) {
      throw core::InputError("CANopen master: node " + std::to_string(config.node) + ": mode " +
                             std::to_string(static_cast<int>(config.mode)) +
                             ", expected 8 (cyclic synchronous position) or 1 (profile position)");
    }
    node.profile_position = config.mode == OperationMode::kProfilePosition;
    heartbeats_.watch(config.node, config.heartbeat_period_ns, now_ns);
  }
}

std::size_t Master::index_of(NodeId node) const noexcept {
  if (node > kMaxNodeId || index_of_[node] == kNoIndex) return count_;
  return index_of_[node];
}

const HeartbeatStatus& Master::heartbeat(std::size_t index) const noexcept {
  return heartbeats_.status(nodes_[index].status.node);
}

void Master::process(const can::CanFrame& frame) noexcept {
  ++counters_.frames_processed;
  if (frame.kind == can::FrameKind::kError) {
    ++counters_.error_frames;
    return;
  }
  if (frame.kind != can::FrameKind::kData || frame.extended) {
    ++counters_.frames_ignored;
    return;
  }
  const auto id = static_cast<NodeId>(frame.id & 0x7FU);
  const std::uint32_t function = frame.id & 0x780U;
  const std::size_t index = id == 0 ? count_ : index_of(id);
  if (index == count_) {
    ++counters_.frames_ignored;
    return;
  }
  Node& node = nodes_[index];
  switch (function) {
    case cob::kTpdo1Base:
      if (decode_tpdo1(frame, node.status.feedback)) {
        node.fresh = true;
        node.status.feedback_received = true;
        node.status.feedback_time_ns = frame.time_ns;
      } else {
        ++counters_.malformed_pdos;
      }
      return;
    case cob::tpdo(2, 0):
      if (!decode_tpdo2(frame, node.status.feedback)) ++counters_.malformed_pdos;
      return;
    case cob::kEmcyBase: {
      EmcyMessage message;
      if (!decode_emcy(frame, message)) {
        ++counters_.frames_ignored;
        return;
      }
      node.status.last_emcy = message;
      ++node.status.emcy_count;
      node.status.emcy_active = !is_error_reset(message);
      node.events.node |= node.status.emcy_active ? node_event::kEmcy : node_event::kEmcyCleared;
      return;
    }
    case cob::kHeartbeatBase:
      switch (heartbeats_.on_frame(frame)) {
        case HeartbeatEvent::kReset:
          node.events.node |= node_event::kReset;
          node.drive.request(DriveRequest::kDisable);
          break;
        case HeartbeatEvent::kRecovered:
          node.events.node |= node_event::kHeartbeatRecovered;
          break;
        case HeartbeatEvent::kStateChanged:
          node.events.node |= node_event::kNmtStateChanged;
          break;
        case HeartbeatEvent::kNone:
        case HeartbeatEvent::kBootUp:
          break;
      }
      return;
    default:
      ++counters_.frames_ignored;
      return;
  }
}

std::span<const can::CanFrame> Master::write_cycle(std::span<const std::int32_t> targets,
                                                   std::int64_t now_ns) noexcept {
  ++counters_.cycles;
  const HeartbeatConsumer::NodeSet lost = heartbeats_.poll(now_ns);
  for (std::size_t i = 0; i < count_; ++i) {
    Node& node = nodes_[i];
    NodeStatus& status = node.status;
    if (lost.test(status.node)) {
      node.events.node |= node_event::kHeartbeatLost;
      node.drive.request(DriveRequest::kDisable);
    }
    status.missed_cycles = node.fresh ? 0 : status.missed_cycles + 1;
    node.fresh = false;
    const std::int32_t commanded = i < targets.size() ? targets[i] : status.feedback.position_actual;
    DriveCommand command =
        node.drive.step(status.feedback.statusword, status.feedback.position_actual, commanded, now_ns);
    if (node.profile_position) {
      const ProfilePositionSetpoint::Output setpoint =
          node.setpoint.step(node.drive.following(), command.target_position, status.feedback.statusword);
      command.controlword |= setpoint.controlword_bits;
      command.target_position = setpoint.target_position;
    }
    node.events.drive |= command.events;
    status.controlword = command.controlword;
    status.target_position = command.target_position;
    out_[i] = encode_rpdo1(status.node, {command.controlword, command.target_position});
  }
  out_[count_] = make_sync();
  return {out_.data(), count_ + 1};
}

void Master::request(std::size_t index, DriveRequest request) noexcept {
  if (index < count_) nodes_[index].drive.request(request);
}

void Master::request_all(DriveRequest request) noexcept {
  for (std::size_t i = 0; i < count_; ++i) nodes_[i].drive.request(request);
}

NodeEvents Master::take_events(std::size_t index) noexcept {
  if (index >= count_) return {};
  const NodeEvents events = nodes_[index].events;
  nodes_[index].events = {};
  return events;
}

bool Master::all_following() const noexcept {
  for (std::size_t i = 0; i < count_; ++i) {
    if (!nodes_[i].drive.following()) return false;
  }
  return true;
}

}  // namespace softgrasp::canopen
