#pragma once
// The CANopen master's cycle: the per-node parts (a Cia402Drive, the last
// TPDO feedback, heartbeat and EMCY state) of the arm's drives and the
// per-cycle work, with the transport outside (as ros2_control's
// read / update / write):
//
//   for each received frame:  master.process(frame);        // read
//   auto out = master.write_cycle(targets, now_ns);         // update
//   for (const auto& f : out) channel.send(f);              // write
//
// process() dispatches by COB-ID: TPDO1 (0x180 + node: statusword and
// position actual), TPDO2 (0x280 + node: velocity actual), EMCY (0x080 +
// node), heartbeat (0x700 + node); SDO responses, SYNC and frames of other
// nodes are counted as ignored, error frames as bus errors.
// write_cycle() steps every node's Cia402Drive on its latest statusword,
// builds each node's RPDO1 (controlword + target position) and then the
// SYNC (0x080, no data), in that order: with transmission type 1 the drives
// take the RPDO over at that SYNC and answer it with their TPDOs, which the
// next cycle's process() calls read.
//
// What the master decides and what it leaves to its owner: drive faults,
// fault resets and the enable path are the Cia402Drive's; a lost heartbeat,
// a node reset and EMCYs are reported as node events (take_events) and the
// owner decides (quick stop the arm, re-run the node's boot). A lost or
// reset node's request falls back to kDisable, so it never re-enables by
// itself when it comes back (a reset drive has lost its PDO mapping, too):
// the owner requests kEnable again once it has dealt with the event. A node whose
// TPDO1 did not arrive since the last cycle keeps its last feedback;
// status().missed_cycles counts the consecutive cycles without it.
//
// Real-time contract: the constructor allocates nothing either (fixed
// arrays) but throws core::InputError for a bad node list; process(),
// write_cycle(), request() and the queries never allocate, never throw.

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>

#include "softgrasp/can/can_frame.hpp"
#include "softgrasp/canopen/cia402_drive.hpp"
#include "softgrasp/canopen/emcy.hpp"
#include "softgrasp/canopen/nmt.hpp"
#include "softgrasp/canopen/pdo.hpp"
#include "softgrasp/canopen/protocol.hpp"

namespace softgrasp::canopen {

/// The SYNC frame: 0x080, no data (no counter: 0x1019 is left 0).
[[nodiscard]] can::CanFrame make_sync() noexcept;

/// One drive on the bus.
struct NodeConfig {
  NodeId node = 0;
  /// kCyclicSynchronousPosition (the joints: the target goes every cycle) or
  /// kProfilePosition (the gripper: a changed target is handed over with the
  /// new set-point handshake, ProfilePositionSetpoint).
  OperationMode mode = OperationMode::kCyclicSynchronousPosition;
  /// The drive's producer heartbeat period (its 0x1017), 0: not watched. [ns]
  std::int64_t heartbeat_period_ns = 100'000'000;
  DriveSettings drive;
};

/// Node events, as a bit set (the drive's own are drive_event bits).
namespace node_event {
inline constexpr std::uint8_t kHeartbeatLost = 1U << 0;
inline constexpr std::uint8_t kHeartbeatRecovered = 1U << 1;
inline constexpr std::uint8_t kReset = 1U << 2;        ///< a boot-up frame nobody asked for
inline constexpr std::uint8_t kEmcy = 1U << 3;         ///< an EMCY with an error code (last_emcy)
inline constexpr std::uint8_t kEmcyCleared = 1U << 4;  ///< an EMCY error reset (0x0000)
inline constexpr std::uint8_t kNmtStateChanged = 1U << 5;
}  // namespace node_event

struct NodeEvents {
  std::uint16_t drive = 0;  ///< drive_event bits since the last take_events
  std::uint8_t node = 0;    ///< node_event bits since the last take_events
};

struct NodeStatus {
  NodeId node = 0;
  /// The latest TPDO1 / TPDO2 contents.
  ArmFeedback feedback;
  /// When TPDO1 last arrived (its receive time). [ns]
  std::int64_t feedback_time_ns = 0;
  /// Consecutive cycles without a TPDO1 (0: this cycle's arrived).
  std::uint32_t missed_cycles = 0;
  bool feedback_received = false;  ///< at least one TPDO1 since construction
  /// The controlword and target position sent in the last cycle. [position units]
  std::uint16_t controlword = 0;
  std::int32_t target_position = 0;
  EmcyMessage last_emcy;
  std::uint32_t emcy_count = 0;
  bool emcy_active = false;  ///< the last EMCY had an error code (not the reset)
};

class Master {
 public:
  static constexpr std::size_t kMaxNodes = 8;
  static constexpr std::size_t kMaxFramesPerCycle = kMaxNodes + 1;

  struct Counters {
    std::uint64_t cycles = 0;
    std::uint64_t frames_processed = 0;
    std::uint64_t frames_ignored = 0;  ///< not for this master's cycle (SDO, other nodes, SYNC)
    std::uint64_t malformed_pdos = 0;  ///< TPDOs shorter than their mapping
    std::uint64_t error_frames = 0;
  };

  /// `nodes`: 1..kMaxNodes distinct node ids; `now_ns` starts the heartbeat watch. [ns]
  Master(std::span<const NodeConfig> nodes, std::int64_t now_ns, double heartbeat_loss_factor = 1.5);

  void process(const can::CanFrame& frame) noexcept;
  /// One cycle: `targets[i]` is node i's commanded target position (in the
  /// order of the config; missing entries hold the actual position). The
  /// frames to send, RPDOs then SYNC, valid until the next call.
  std::span<const can::CanFrame> write_cycle(std::span<const std::int32_t> targets,
                                             std::int64_t now_ns) noexcept;

  void request(std::size_t index, DriveRequest request) noexcept;
  void request_all(DriveRequest request) noexcept;
  /// Returns and clears the node's events.
  NodeEvents take_events(std::size_t index) noexcept;

  [[nodiscard]] std::size_t size() const noexcept { return count_; }
  /// The position of `node` in the config, or size() if it is not on this master.
  [[nodiscard]] std::size_t index_of(NodeId node) const noexcept;
  [[nodiscard]] const NodeStatus& status(std::size_t index) const noexcept { return nodes_[index].status; }
  [[nodiscard]] const Cia402Drive& drive(std::size_t index) const noexcept { return nodes_[index].drive; }
  [[nodiscard]] const HeartbeatStatus& heartbeat(std::size_t index) const noexcept;
  [[nodiscard]] HeartbeatConsumer& heartbeats() noexcept { return heartbeats_; }
  /// Every node in Operation enabled and following its commanded target.
  [[nodiscard]] bool all_following() const noexcept;
  [[nodiscard]] const Counters& counters() const noexcept { return counters_; }

 private:
  struct Node {
    NodeStatus status;
    Cia402Drive drive{DriveSettings{}};
    bool profile_position = false;
    ProfilePositionSetpoint setpoint;
    NodeEvents events;
    bool fresh = false;  // TPDO1 since the last cycle
  };

  std::array<Node, kMaxNodes> nodes_{};
  std::size_t count_ = 0;
  std::array<std::uint8_t, kMaxNodeId + 1> index_of_{};
  HeartbeatConsumer heartbeats_;
  std::array<can::CanFrame, kMaxFramesPerCycle> out_{};
  Counters counters_;
};

}  // namespace softgrasp::canopen
