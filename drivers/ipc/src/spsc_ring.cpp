#include "softgrasp/ipc/spsc_ring.hpp"

#include <atomic>
#include <cstring>

#include "softgrasp/ipc/atomic_word.hpp"

namespace softgrasp::ipc {

using detail::load;
using detail::store;

SpscRing::SpscRing(std::byte* region, std::uint32_t capacity, std::size_t payload_size,
                   std::size_t payload_align) noexcept
    : region_(region),
      head_(reinterpret_cast<std::uint64_t*>(region + RingLayout::kHeadOffset)),
      dropped_(reinterpret_cast<std::uint64_t*>(region + RingLayout::kDroppedOffset)),
      tail_(reinterpret_cast<std::uint64_t*>(region + RingLayout::kTailOffset)),
      capacity_(capacity),
      mask_(std::uint64_t{capacity} - 1),
      payload_size_(payload_size),
      payload_offset_(RingLayout::entry_payload_offset(payload_align)),
      stride_(RingLayout::entry_stride(payload_size, payload_align)),
      cached_tail_(load(*tail_, std::memory_order_acquire)),
      cached_head_(load(*head_, std::memory_order_acquire)) {}

std::byte* SpscRing::entry_(std::uint64_t index) const noexcept {
  return region_ + RingLayout::kEntriesOffset + (index & mask_) * stride_;
}

bool SpscRing::try_push(const void* payload, std::int64_t write_time_ns) noexcept {
  const std::uint64_t head = load(*head_, std::memory_order_relaxed);  // only we write it
  if (head - cached_tail_ >= capacity_) {
    // Looks full: refresh the consumer's index (acquire: its copy-out of
    // that entry is complete before we overwrite it).
    cached_tail_ = load(*tail_, std::memory_order_acquire);
    if (head - cached_tail_ >= capacity_) {
      store(*dropped_, load(*dropped_, std::memory_order_relaxed) + 1, std::memory_order_relaxed);
      return false;
    }
  }
  std::byte* e = entry_(head);
  std::memcpy(e, &write_time_ns, 8);
  std::memcpy(e + 8, &head, 8);
  std::memcpy(e + payload_offset_, payload, payload_size_);
  store(*head_, head + 1, std::memory_order_release);  // publish the entry
  return true;
}

std::uint64_t SpscRing::dropped() const noexcept { return load(*dropped_, std::memory_order_relaxed); }

RingPop SpscRing::try_pop(void* out) noexcept {
  RingPop r;
  const std::uint64_t tail = load(*tail_, std::memory_order_relaxed);  // only we write it
  if (cached_head_ == tail) {
    cached_head_ = load(*head_, std::memory_order_acquire);  // sees the entry's bytes
    if (cached_head_ == tail) return r;                      // kEmpty
  }
  if (cached_head_ - tail > capacity_) {
    // Impossible with one correct producer (e.g. a second producer or
    // consumer scribbled the indices): never hand out such an entry.
    r.outcome = PopOutcome::kInconsistent;
    return r;
  }
  const std::byte* e = entry_(tail);
  std::uint64_t stamp = 0;
  std::memcpy(&r.write_time_ns, e, 8);
  std::memcpy(&stamp, e + 8, 8);
  if (stamp != tail) {
    r.outcome = PopOutcome::kInconsistent;
    return r;
  }
  std::memcpy(out, e + payload_offset_, payload_size_);
  store(*tail_, tail + 1, std::memory_order_release);  // entry free for the producer
  r.outcome = PopOutcome::kOk;
  r.index = tail;
  return r;
}

std::uint64_t SpscRing::discard_all() noexcept {
  const std::uint64_t tail = load(*tail_, std::memory_order_relaxed);
  cached_head_ = load(*head_, std::memory_order_acquire);
  if (cached_head_ - tail > capacity_) return 0;
  store(*tail_, cached_head_, std::memory_order_release);
  return cached_head_ - tail;
}

std::uint64_t SpscRing::discard_older_than(std::int64_t time_ns) noexcept {
  const std::uint64_t tail = load(*tail_, std::memory_order_relaxed);
  cached_head_ = load(*head_, std::memory_order_acquire);
  if (cached_head_ - tail > capacity_) return 0;
  std::uint64_t next = tail;
  for (; next != cached_head_; ++next) {
    std::int64_t written = 0;
    std::memcpy(&written, entry_(next), 8);
    if (written >= time_ns) break;
  }
  if (next != tail) store(*tail_, next, std::memory_order_release);
  return next - tail;
}

std::uint64_t SpscRing::backlog() const noexcept {
  return load(*head_, std::memory_order_acquire) - load(*tail_, std::memory_order_relaxed);
}

}  // namespace softgrasp::ipc
