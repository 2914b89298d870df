#pragma once
// A bounded single-producer / single-consumer FIFO in shared memory, for
// channels where every message matters (gripper commands).
//
// Region layout (offsets from the region start, docs/ipc.md):
//   0    u64 head      next index the producer writes    (producer's line)
//   8    u64 dropped   pushes refused because full       (producer's line)
//   64   u64 tail      next index the consumer reads     (consumer's line)
//   128  entries       capacity x stride; entry i % capacity holds message i
//   entry: 0 i64 write_time [ns], 8 u64 index, payload at
//          round_up(16, align), stride a multiple of 64 (no false sharing)
//
// Overflow policy: drop-newest. When capacity messages are unread, push()
// refuses the new one, counts it in `dropped` and returns false, so the
// producer knows at once (the daemon treats it as a fault: its consumer is
// not keeping up). Overwrite-oldest would have to race with the consumer on
// the entry being overwritten and would lose commands silently.
//
// Ordering: the producer copies the entry with plain stores and publishes
// it with head.store(release); the consumer's head.load(acquire) makes the
// entry visible, it copies it out and frees it with tail.store(release),
// which the producer acquires before reusing the entry. An entry is never
// accessed by both sides at once, so plain memcpy is race-free here.
// A producer that dies mid-copy never published the entry; a consumer that
// dies mid-copy never advanced tail, so a restarted consumer reads that
// message again (at-least-once; commands carry a sequence to de-duplicate).

#include <cstddef>
#include <cstdint>

namespace softgrasp::ipc {

struct RingLayout {
  static constexpr std::size_t kHeadOffset = 0;
  static constexpr std::size_t kDroppedOffset = 8;
  static constexpr std::size_t kTailOffset = 64;
  static constexpr std::size_t kEntriesOffset = 128;
  static constexpr std::size_t kEntryHeaderSize = 16;
  static constexpr std::uint32_t kMaxCapacity = 1u << 16;

  [[nodiscard]] static constexpr std::size_t entry_payload_offset(std::size_t align) noexcept {
    return (kEntryHeaderSize + align - 1) / align * align;
  }
  [[nodiscard]] static constexpr std::size_t entry_stride(std::size_t payload_size,
                                                          std::size_t align) noexcept {
    return (entry_payload_offset(align) + payload_size + 63) / 64 * 64;
  }
  [[nodiscard]] static constexpr std::size_t region_size(std::uint32_t capacity, std::size_t payload_size,
                                                         std::size_t align) noexcept {
    return kEntriesOffset + std::size_t{capacity} * entry_stride(payload_size, align);
  }
  [[nodiscard]] static constexpr bool valid_capacity(std::uint64_t capacity) noexcept {
    return capacity >= 1 && capacity <= kMaxCapacity && (capacity & (capacity - 1)) == 0;
  }
};

enum class PopOutcome : std::uint8_t {
  kOk,            ///< one message copied out
  kEmpty,         ///< nothing unread
  kInconsistent,  ///< indices or entry stamp impossible for a correct producer
};

struct RingPop {
  PopOutcome outcome = PopOutcome::kEmpty;
  std::uint64_t index = 0;  ///< message index in this generation (0-based)
  std::int64_t write_time_ns = 0;
};

/// Non-owning view over a ring region. Keeps each side's cached copy of the
/// other side's index so the common case touches one shared line.
class SpscRing {
 public:
  SpscRing() noexcept = default;
  SpscRing(std::byte* region, std::uint32_t capacity, std::size_t payload_size,
           std::size_t payload_align) noexcept;

  // --- producer ---
  /// False (and dropped + 1) when full; never blocks.
  [[nodiscard]] bool try_push(const void* payload, std::int64_t write_time_ns) noexcept;
  [[nodiscard]] std::uint64_t dropped() const noexcept;

  // --- consumer ---
  [[nodiscard]] RingPop try_pop(void* out) noexcept;
  /// Marks everything currently queued as read; returns how many.
  std::uint64_t discard_all() noexcept;
  /// Consumer: drops the entries written before `time_ns` (the producer's
  /// clock; entries are in write order); returns how many.
  std::uint64_t discard_older_than(std::int64_t time_ns) noexcept;
  /// Unread messages right now (exact on the consumer side).
  [[nodiscard]] std::uint64_t backlog() const noexcept;

  [[nodiscard]] bool valid() const noexcept { return region_ != nullptr; }
  [[nodiscard]] std::uint32_t capacity() const noexcept { return capacity_; }

 private:
  [[nodiscard]] std::byte* entry_(std::uint64_t index) const noexcept;

  std::byte* region_ = nullptr;
  std::uint64_t* head_ = nullptr;
  std::uint64_t* dropped_ = nullptr;
  std::uint64_t* tail_ = nullptr;
  std::uint32_t capacity_ = 0;
  std::uint64_t mask_ = 0;
  std::size_t payload_size_ = 0;
  std::size_t payload_offset_ = 0;
  std::size_t stride_ = 0;
  std::uint64_t cached_tail_ = 0;  // producer's view of tail
  std::uint64_t cached_head_ = 0;  // consumer's view of head
};

}  // namespace softgrasp::ipc
