#include "softgrasp/ipc/seqlock_slot.hpp"

#include <atomic>

namespace softgrasp::ipc {

using detail::load;
using detail::store;

SeqlockSlot::SeqlockSlot(std::byte* region, std::size_t payload_size) noexcept
    : sequence_(reinterpret_cast<std::uint64_t*>(region + SeqlockLayout::kSequenceOffset)),
      write_time_(reinterpret_cast<std::int64_t*>(region + SeqlockLayout::kWriteTimeOffset)),
      payload_(reinterpret_cast<std::uint64_t*>(region + SeqlockLayout::kPayloadOffset)),
      payload_size_(payload_size) {}

namespace {
// ThreadSanitizer does not model std::atomic_thread_fence (GCC says so with
// -Wtsan, an error under -Werror), so under TSan the slot uses the other
// race-free seqlock of Boehm's paper: the writer's data stores are release
// stores and the reader's data loads acquire loads. A reader that loads a
// word of a newer write then synchronises with that write's data store,
// which is sequenced after its odd sequence store, so s2 sees at least that
// store, exactly as the fence pair guarantees. The protocol stays the same
// and TSan sees every happens-before edge it relies on; on x86-64 both
// forms compile to plain moves, the fences only restrict the compiler less.
// Nothing is suppressed: every access remains a checked atomic access.
#if defined(__SANITIZE_THREAD__)
constexpr bool kFenceFree = true;
#else
constexpr bool kFenceFree = false;
#endif
constexpr std::memory_order kDataStoreOrder =
    kFenceFree ? std::memory_order_release : std::memory_order_relaxed;
constexpr std::memory_order kDataLoadOrder =
    kFenceFree ? std::memory_order_acquire : std::memory_order_relaxed;

inline void writer_fence() noexcept {
  if constexpr (!kFenceFree) std::atomic_thread_fence(std::memory_order_release);
}
inline void reader_fence() noexcept {
  if constexpr (!kFenceFree) std::atomic_thread_fence(std::memory_order_acquire);
}

// The writer's start value: its own last even sequence. After an abandoned
// write (odd, test hook) it moves on to the next even value, so the
// sequence stays monotonic and never passes through a stale even value a
// reader may hold as s1.
std::uint64_t next_even(std::uint64_t seq) noexcept { return (seq + 1) & ~std::uint64_t{1}; }
}  // namespace

void SeqlockSlot::write(const void* payload, std::int64_t write_time_ns) noexcept {
  // Single writer: reading our own last store needs no ordering.
  const std::uint64_t s = next_even(load(*sequence_, std::memory_order_relaxed));
  store(*sequence_, s + 1, std::memory_order_relaxed);
  // Release fence: no data store below may become visible before the odd
  // sequence (Boehm's writer; a release *store* of s+1 would not suffice,
  // it orders only earlier accesses). Under TSan: release data stores.
  writer_fence();
  store(*write_time_, write_time_ns, kDataStoreOrder);
  detail::store_words(payload_, static_cast<const std::byte*>(payload), payload_size_, kDataStoreOrder);
  // Release store: every data store above is visible before the even value.
  store(*sequence_, s + 2, std::memory_order_release);
}

void SeqlockSlot::abandon_write(const void* payload, std::size_t prefix_bytes,
                                std::int64_t write_time_ns) noexcept {
  const std::uint64_t s = next_even(load(*sequence_, std::memory_order_relaxed));
  store(*sequence_, s + 1, std::memory_order_relaxed);
  writer_fence();
  store(*write_time_, write_time_ns, kDataStoreOrder);
  detail::store_words(payload_, static_cast<const std::byte*>(payload),
                      prefix_bytes < payload_size_ ? prefix_bytes : payload_size_, kDataStoreOrder);
  // ...and no even store: the "crash" happens here.
}

std::uint64_t SeqlockSlot::sequence() const noexcept { return load(*sequence_, std::memory_order_acquire); }

SlotRead SeqlockSlot::read(void* out, std::uint32_t max_attempts) const noexcept {
  SlotRead r;
  if (max_attempts == 0) max_attempts = 1;
  auto* dst = static_cast<std::byte*>(out);
  for (r.attempts = 1;; ++r.attempts) {
    // Acquire: the data loads below cannot move above it, and they see at
    // least the write that produced s1.
    const std::uint64_t s1 = load(*sequence_, std::memory_order_acquire);
    if (s1 == 0) {
      r.outcome = SlotOutcome::kEmpty;
      return r;
    }
    if ((s1 & 1) != 0) {
      r.outcome = SlotOutcome::kWriteInProgress;
    } else {
      const std::int64_t t = load(*write_time_, kDataLoadOrder);
      detail::load_words(dst, payload_, payload_size_, kDataLoadOrder);
      // Acquire fence: the data loads above are ordered before the s2 load;
      // if any of them saw a newer write, s2 sees at least its odd store.
      reader_fence();
      const std::uint64_t s2 = load(*sequence_, std::memory_order_relaxed);
      if (s1 == s2) {
        r.outcome = SlotOutcome::kOk;
        r.sequence = s1;
        r.write_time_ns = t;
        return r;
      }
      r.outcome = SlotOutcome::kChanged;
    }
    if (r.attempts >= max_attempts) return r;
    detail::cpu_relax();
  }
}

}  // namespace softgrasp::ipc
