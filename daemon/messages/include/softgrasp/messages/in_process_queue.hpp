#pragma once
// Lock-free hand-over between the loop thread and the daemon's non-RT
// threads, in process memory. The same protocols as the driver channels
// (drivers/ipc: SpscRing for every-message-counts queues, SeqlockSlot for
// latest values), over a buffer this object owns instead of a shm segment,
// so there is one implementation of each to test and reason about.
//
//   InProcessQueue<T, N>  one producer, one consumer, drop-newest when full
//                         (loop → DDS publisher: state, plans, transitions)
//   InProcessSlot<T>      one writer, any readers, latest value wins
//                         (command thread → loop: the pending command/goal)
//
// Setup (construction) allocates; push/pop/write/read never do and never block.

#include <cstddef>
#include <cstdint>
#include <memory>
#include <new>
#include <type_traits>

#include "softgrasp/ipc/seqlock_slot.hpp"
#include "softgrasp/ipc/spsc_ring.hpp"

namespace softgrasp::messages {

namespace detail {
struct AlignedDelete {
  void operator()(std::byte* p) const noexcept { ::operator delete[](p, std::align_val_t{64}); }
};
using AlignedBuffer = std::unique_ptr<std::byte[], AlignedDelete>;
inline AlignedBuffer make_zeroed_buffer(std::size_t bytes) {
  auto* p = static_cast<std::byte*>(::operator new[](bytes, std::align_val_t{64}));
  for (std::size_t i = 0; i < bytes; ++i) p[i] = std::byte{0};
  return AlignedBuffer(p);
}
}  // namespace detail

template <class T, std::uint32_t Capacity>
class InProcessQueue {
  static_assert(std::is_trivially_copyable_v<T>);
  static_assert(ipc::RingLayout::valid_capacity(Capacity), "capacity: a power of two in [1, 65536]");

 public:
  InProcessQueue()
      : buffer_(detail::make_zeroed_buffer(ipc::RingLayout::region_size(Capacity, sizeof(T), alignof(T)))),
        producer_(buffer_.get(), Capacity, sizeof(T), alignof(T)),
        consumer_(buffer_.get(), Capacity, sizeof(T), alignof(T)) {}
  InProcessQueue(const InProcessQueue&) = delete;
  InProcessQueue& operator=(const InProcessQueue&) = delete;

  /// Producer thread only. False when full (the sample is dropped and counted).
  [[nodiscard]] bool try_push(const T& value, std::int64_t time_ns = 0) noexcept {
    return producer_.try_push(&value, time_ns);
  }
  /// Consumer thread only. False when empty.
  [[nodiscard]] bool try_pop(T& out) noexcept {
    return consumer_.try_pop(&out).outcome == ipc::PopOutcome::kOk;
  }
  [[nodiscard]] std::uint64_t dropped() const noexcept { return producer_.dropped(); }

 private:
  detail::AlignedBuffer buffer_;
  // Two views: each side keeps its own cached copy of the other's index.
  ipc::SpscRing producer_;
  ipc::SpscRing consumer_;
};

template <class T>
class InProcessSlot {
  static_assert(std::is_trivially_copyable_v<T>);

 public:
  InProcessSlot()
      : buffer_(detail::make_zeroed_buffer(ipc::SeqlockLayout::region_size(sizeof(T)))),
        slot_(buffer_.get(), sizeof(T)) {}
  InProcessSlot(const InProcessSlot&) = delete;
  InProcessSlot& operator=(const InProcessSlot&) = delete;

  /// Writer thread only.
  void write(const T& value, std::int64_t time_ns = 0) noexcept { slot_.write(&value, time_ns); }
  /// Sequence of the latest write (even; 2 × writes). Cheap "anything new?".
  [[nodiscard]] std::uint64_t sequence() const noexcept { return slot_.sequence(); }
  /// Copies the latest value; false if never written or a write kept
  /// overlapping (retry next tick).
  [[nodiscard]] bool read(T& out, std::uint64_t* sequence = nullptr) const noexcept {
    const ipc::SlotRead r = slot_.read(&out, 4);
    if (sequence != nullptr) *sequence = r.sequence;
    return r.outcome == ipc::SlotOutcome::kOk;
  }

 private:
  detail::AlignedBuffer buffer_;
  ipc::SeqlockSlot slot_;
};

}  // namespace softgrasp::messages
