#pragma once
// An in-process CAN bus: the mock transport of the arm driver and the bus the
// simulated CiA 402 drives live on (as Lely's virtual bus for tests).
//
// Participants are of two kinds:
//  - channels (CanChannel), opened with open_channel(): what the CANopen
//    master uses, exactly as it would use a SocketCAN interface;
//  - nodes (VirtualNode): simulated devices the bus calls back, in bus order,
//    for every frame and whenever bus time advances. A node answers through
//    the Transmitter it is handed; its frames go on the bus after the frame
//    being delivered, as on a real bus.
// A frame reaches every participant except its sender, stamped with the bus
// clock. The clock is a function pointer so tests step time by hand
// (deterministic heartbeats and motion, no sleeping); with the real
// monotonic clock, wait_readable() sleeps in short steps.
//
// Real-time contract: after open_channel()/attach() (setup), send, receive
// and the delivery to nodes do not allocate, unless a recorder is set
// (tests only). One mutex guards the bus: it is a mock, so a lock held for
// the microseconds of a delivery is acceptable; the real backend has none.
//
// Fault injection (the bus's own faults; a node injects its own): frames
// dropped by identifier, bus-off and restart, frames (e.g. error frames)
// injected as if from an unseen node.

#include <cstddef>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "softgrasp/can/can_channel.hpp"
#include "softgrasp/can/can_frame.hpp"

namespace softgrasp::can {

/// Nanoseconds on the bus clock.
using ClockFn = std::int64_t (*)() noexcept;

/// CLOCK_MONOTONIC [ns].
[[nodiscard]] std::int64_t monotonic_now_ns() noexcept;

/// What a node may do while the bus calls it: put frames on the bus.
class Transmitter {
 public:
  virtual ~Transmitter() = default;
  /// Queues a frame behind the one being delivered; kBusOff while the bus is off.
  virtual IoStatus send(const CanFrame& frame) noexcept = 0;
  /// The bus time of the delivery. [ns]
  [[nodiscard]] virtual std::int64_t now_ns() const noexcept = 0;
};

/// A simulated device. Called under the bus lock: never call back into the bus.
class VirtualNode {
 public:
  virtual ~VirtualNode() = default;
  /// A frame another participant put on the bus (frame.time_ns = bus time).
  virtual void on_frame(const CanFrame& frame, Transmitter& tx) noexcept = 0;
  /// Bus time advanced to tx.now_ns() (called before frames of that instant are delivered).
  virtual void on_time(Transmitter& tx) noexcept = 0;
};

struct VirtualBusOptions {
  /// Frames each channel can hold before it overruns (a socket's receive buffer).
  std::size_t receive_queue_frames = 4096;
  /// Frames queued by nodes while one delivery is in progress.
  std::size_t pending_frames = 4096;
  ClockFn clock = &monotonic_now_ns;
};

class VirtualBus {
 public:
  explicit VirtualBus(VirtualBusOptions options = {});
  ~VirtualBus();
  VirtualBus(const VirtualBus&) = delete;
  VirtualBus& operator=(const VirtualBus&) = delete;
  VirtualBus(VirtualBus&&) = delete;
  VirtualBus& operator=(VirtualBus&&) = delete;

  /// A channel on this bus, named "virtual:<name>". The bus must outlive it.
  [[nodiscard]] std::unique_ptr<CanChannel> open_channel(std::string name);
  /// Attaches a node; it must outlive the bus (or be detached first).
  void attach(VirtualNode& node);
  void detach(VirtualNode& node);

  /// Brings bus time to the clock's now: calls every node's on_time and
  /// delivers what they send. Channels call it on receive/wait_readable;
  /// tests call it after stepping a manual clock.
  void advance() noexcept;

  /// Puts a frame on the bus as if from a node nobody simulates.
  void inject(const CanFrame& frame) noexcept;
  /// Drops the next `count` frames with this identifier (any sender).
  void drop_frames(std::uint32_t id, std::uint32_t count) noexcept;
  /// Bus-off (true): every send fails with kBusOff and channels receive a
  /// CAN_ERR_BUSOFF error frame; restart (false): CAN_ERR_RESTARTED.
  void set_bus_off(bool bus_off) noexcept;
  [[nodiscard]] BusState state() const noexcept;

  /// Every frame that passes on the bus, in order, is appended (allocates: tests only).
  void record_to(std::vector<CanFrame>* trace) noexcept;

  [[nodiscard]] ClockFn clock() const noexcept { return options_.clock; }

 private:
  class Channel;
  class NodeTransmitter;
  friend class Channel;
  friend class NodeTransmitter;

  IoStatus transmit_locked(const CanFrame& frame, const void* sender) noexcept;
  void deliver_pending_locked() noexcept;
  void deliver_locked(const CanFrame& frame, const void* sender) noexcept;
  void advance_locked() noexcept;
  void remove_channel(Channel* channel) noexcept;

  VirtualBusOptions options_;
  mutable std::mutex mutex_;
  std::vector<Channel*> channels_;
  std::vector<VirtualNode*> nodes_;
  struct Pending {
    CanFrame frame;
    const void* sender = nullptr;
  };
  std::vector<Pending> pending_;  // a FIFO: [pending_head_, pending_.size())
  std::size_t pending_head_ = 0;
  bool delivering_ = false;
  bool bus_off_ = false;
  struct Drop {
    std::uint32_t id = 0;
    std::uint32_t count = 0;
  };
  std::vector<Drop> drops_;
  std::vector<CanFrame>* trace_ = nullptr;
  std::int64_t last_time_ns_ = 0;
};

}  // namespace softgrasp::can
