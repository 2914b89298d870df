#include "softgrasp/can/virtual_bus.hpp"

#include <time.h>

#include <algorithm>
#include <utility>

#include "softgrasp/can/error_frame.hpp"
#include "softgrasp/core/error.hpp"

namespace softgrasp::can {

std::int64_t monotonic_now_ns() noexcept {
  timespec ts{};
  ::clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

/// A fixed-capacity FIFO of frames (a socket's receive queue): no allocation after construction.
class FrameRing {
 public:
  explicit FrameRing(std::size_t capacity) : frames_(std::max<std::size_t>(capacity, 1)) {}
  bool push(const CanFrame& frame) noexcept {
    if (count_ == frames_.size()) return false;
    frames_[(head_ + count_) % frames_.size()] = frame;
    ++count_;
    return true;
  }
  bool pop(CanFrame& frame) noexcept {
    if (count_ == 0) return false;
    frame = frames_[head_];
    head_ = (head_ + 1) % frames_.size();
    --count_;
    return true;
  }
  [[nodiscard]] bool empty() const noexcept { return count_ == 0; }

 private:
  std::vector<CanFrame> frames_;
  std::size_t head_ = 0;
  std::size_t count_ = 0;
};

class VirtualBus::Channel final : public CanChannel {
 public:
  Channel(VirtualBus& bus, std::string name, std::size_t capacity)
      : bus_(bus), name_("virtual:" + std::move(name)), queue_(capacity) {}
  ~Channel() override { bus_.remove_channel(this); }

  IoStatus send(const CanFrame& frame) noexcept override {
    if (!is_well_formed(frame)) {
      ++counters_.send_failures;
      return IoStatus::kError;
    }
    std::lock_guard lock(bus_.mutex_);
    bus_.advance_locked();
    const IoStatus status = bus_.transmit_locked(frame, this);
    if (status == IoStatus::kOk) {
      ++counters_.frames_sent;
    } else {
      ++counters_.send_failures;
    }
    return status;
  }

  IoStatus receive(CanFrame& frame) noexcept override {
    std::lock_guard lock(bus_.mutex_);
    bus_.advance_locked();
    return queue_.pop(frame) ? IoStatus::kOk : IoStatus::kEmpty;
  }

  IoStatus wait_readable(std::int64_t deadline_ns) noexcept override {
    // Polling in short sleeps: this is the mock; SocketCAN uses poll(2).
    constexpr std::int64_t kStepNs = 50'000;
    for (;;) {
      std::int64_t now = 0;
      {
        std::lock_guard lock(bus_.mutex_);
        bus_.advance_locked();
        if (!queue_.empty()) return IoStatus::kOk;
        now = bus_.options_.clock();
      }
      if (now >= deadline_ns || bus_.options_.clock != &monotonic_now_ns) return IoStatus::kEmpty;
      const std::int64_t wake = std::min(deadline_ns, now + kStepNs);
      const timespec ts{.tv_sec = wake / 1'000'000'000, .tv_nsec = wake % 1'000'000'000};
      ::clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr);
    }
  }

  [[nodiscard]] BusState bus_state() const noexcept override { return bus_.state(); }
  [[nodiscard]] ChannelCounters counters() const noexcept override {
    std::lock_guard lock(bus_.mutex_);
    return counters_;
  }
  [[nodiscard]] std::string_view name() const noexcept override { return name_; }

  // Called with the bus lock held.
  void enqueue_locked(const CanFrame& frame) noexcept {
    if (queue_.push(frame)) {
      ++counters_.frames_received;
      if (frame.kind == FrameKind::kError) ++counters_.error_frames_received;
    } else {
      ++counters_.receive_overruns;
    }
  }

 private:
  VirtualBus& bus_;
  std::string name_;
  FrameRing queue_;
  ChannelCounters counters_;
};

class VirtualBus::NodeTransmitter final : public Transmitter {
 public:
  NodeTransmitter(VirtualBus& bus, const VirtualNode* node) : bus_(bus), node_(node) {}
  IoStatus send(const CanFrame& frame) noexcept override {
    if (!is_well_formed(frame)) return IoStatus::kError;
    return bus_.transmit_locked(frame, node_);
  }
  [[nodiscard]] std::int64_t now_ns() const noexcept override { return bus_.last_time_ns_; }

 private:
  VirtualBus& bus_;
  const VirtualNode* node_;
};

VirtualBus::VirtualBus(VirtualBusOptions options) : options_(options) {
  if (options_.clock == nullptr) throw core::InputError("virtual CAN bus: no clock given");
  pending_.reserve(options_.pending_frames);
  drops_.reserve(16);
  last_time_ns_ = options_.clock();
}

VirtualBus::~VirtualBus() = default;

std::unique_ptr<CanChannel> VirtualBus::open_channel(std::string name) {
  auto channel = std::make_unique<Channel>(*this, std::move(name), options_.receive_queue_frames);
  std::lock_guard lock(mutex_);
  channels_.push_back(channel.get());
  return channel;
}

void VirtualBus::attach(VirtualNode& node) {
  std::lock_guard lock(mutex_);
  nodes_.push_back(&node);
}

void VirtualBus::detach(VirtualNode& node) {
  std::lock_guard lock(mutex_);
  std::erase(nodes_, &node);
}

void VirtualBus::remove_channel(Channel* channel) noexcept {
  std::lock_guard lock(mutex_);
  std::erase(channels_, channel);
}

void VirtualBus::advance() noexcept {
  std::lock_guard lock(mutex_);
  advance_locked();
}

void VirtualBus::advance_locked() noexcept {
  if (delivering_) return;
  const std::int64_t now = options_.clock();
  if (now <= last_time_ns_) return;
  last_time_ns_ = now;
  delivering_ = true;
  for (VirtualNode* node : nodes_) {
    NodeTransmitter tx(*this, node);
    node->on_time(tx);
  }
  delivering_ = false;
  deliver_pending_locked();
}

IoStatus VirtualBus::transmit_locked(const CanFrame& frame, const void* sender) noexcept {
  if (bus_off_) return IoStatus::kBusOff;
  for (Drop& drop : drops_) {
    if (drop.count > 0 && drop.id == frame.id && frame.kind != FrameKind::kError) {
      --drop.count;
      return IoStatus::kOk;  // lost on the way: the sender cannot tell
    }
  }
  // pending_ is emptied after each delivery round, so its size bounds a round.
  if (pending_.size() >= options_.pending_frames) return IoStatus::kTxQueueFull;
  CanFrame stamped = frame;
  stamped.time_ns = last_time_ns_;
  pending_.push_back(Pending{stamped, sender});
  if (!delivering_) deliver_pending_locked();
  return IoStatus::kOk;
}

void VirtualBus::deliver_pending_locked() noexcept {
  delivering_ = true;
  while (pending_head_ < pending_.size()) {
    const Pending next = pending_[pending_head_++];
    deliver_locked(next.frame, next.sender);
  }
  pending_.clear();
  pending_head_ = 0;
  delivering_ = false;
}

void VirtualBus::deliver_locked(const CanFrame& frame, const void* sender) noexcept {
  if (trace_ != nullptr) trace_->push_back(frame);
  for (Channel* channel : channels_) {
    if (channel != sender) channel->enqueue_locked(frame);
  }
  for (VirtualNode* node : nodes_) {
    if (node == sender) continue;
    NodeTransmitter tx(*this, node);
    node->on_frame(frame, tx);
  }
}

void VirtualBus::inject(const CanFrame& frame) noexcept {
  std::lock_guard lock(mutex_);
  advance_locked();
  CanFrame stamped = frame;
  stamped.time_ns = last_time_ns_;
  delivering_ = true;
  deliver_locked(stamped, nullptr);
  delivering_ = false;
  deliver_pending_locked();
}

void VirtualBus::drop_frames(std::uint32_t id, std::uint32_t count) noexcept {
  std::lock_guard lock(mutex_);
  for (Drop& drop : drops_) {
    if (drop.id == id) {
      drop.count = count;
      return;
    }
  }
  if (drops_.size() < drops_.capacity()) drops_.push_back(Drop{id, count});
}

void VirtualBus::set_bus_off(bool bus_off) noexcept {
  std::lock_guard lock(mutex_);
  if (bus_off_ == bus_off) return;
  bus_off_ = bus_off;
  CanFrame error = make_error_frame(bus_off ? error_class::kBusOff : error_class::kRestarted);
  error.time_ns = last_time_ns_;
  // The controller reports its own state to its host only: channels, not nodes.
  for (Channel* channel : channels_) channel->enqueue_locked(error);
}

BusState VirtualBus::state() const noexcept {
  std::lock_guard lock(mutex_);
  return bus_off_ ? BusState::kBusOff : BusState::kErrorActive;
}

void VirtualBus::record_to(std::vector<CanFrame>* trace) noexcept {
  std::lock_guard lock(mutex_);
  trace_ = trace;
}

}  // namespace softgrasp::can
