#pragma once
// A single-producer seqlock over one latest-value slot in shared memory.
//
// Region layout (offsets from the region start, docs/ipc.md):
//   0   u64 sequence     even: stable, odd: a write is in progress;
//                        sequence / 2 = completed writes
//   8   i64 write_time   producer clock [ns], protected by the sequence
//   64  payload words    ceil(size / 8) u64, from its own cache line
//
// Protocol (Boehm 2012, the fence formulation), single writer:
//   writer: s = seq (its own value, even)
//           seq.store(s + 1, relaxed)
//           fence(release)            // orders the odd store before the data
//           data words .store(relaxed)
//           seq.store(s + 2, release) // orders the data before the even store
//   reader: s1 = seq.load(acquire); odd -> retry
//           data words .load(relaxed)
//           fence(acquire)            // orders the data loads before s2
//           s2 = seq.load(relaxed); s1 != s2 -> retry
// If any data word the reader loaded came from a write that started after
// s1 (i.e. after the writer's s+1 store), the release fence / acquire fence
// pair makes that s+1 store happen-before the s2 load, so s2 != s1 and the
// copy is thrown away. If s1 == s2 (even), every word came from the write
// that produced s1. All shared accesses are atomic, so there is no data race
// and no undefined behaviour, even on the torn attempts.

#include <cstddef>
#include <cstdint>

#include "softgrasp/ipc/atomic_word.hpp"

namespace softgrasp::ipc {

struct SeqlockLayout {
  static constexpr std::size_t kSequenceOffset = 0;
  static constexpr std::size_t kWriteTimeOffset = 8;
  static constexpr std::size_t kPayloadOffset = 64;
  [[nodiscard]] static constexpr std::size_t region_size(std::size_t payload_size) noexcept {
    return kPayloadOffset + detail::round_up(payload_size, 64);
  }
};

enum class SlotOutcome : std::uint8_t {
  kOk,               ///< consistent copy in the destination
  kEmpty,            ///< never written (sequence 0)
  kWriteInProgress,  ///< the last attempt saw an odd sequence
  kChanged,          ///< the last attempt overlapped a write that completed
};

struct SlotRead {
  SlotOutcome outcome = SlotOutcome::kEmpty;
  std::uint32_t attempts = 0;  ///< attempts made (>= 1)
  std::uint64_t sequence = 0;  ///< raw (even) sequence of the copied value
  std::int64_t write_time_ns = 0;
};

/// Non-owning view over a slot region (the mapping is owned elsewhere).
class SeqlockSlot {
 public:
  SeqlockSlot() noexcept = default;
  SeqlockSlot(std::byte* region, std::size_t payload_size) noexcept;

  // --- producer (exactly one) ---
  void write(const void* payload, std::int64_t write_time_ns) noexcept;
  /// Test hook simulating a crash inside write(): makes the sequence odd and
  /// copies only the first `prefix_bytes`, then returns without finishing.
  void abandon_write(const void* payload, std::size_t prefix_bytes, std::int64_t write_time_ns) noexcept;

  // --- readers (any number; never writes to the region) ---
  /// Up to `max_attempts` (>= 1) attempts to copy a consistent value into
  /// `out` (payload_size bytes). `out` is unspecified unless kOk.
  [[nodiscard]] SlotRead read(void* out, std::uint32_t max_attempts) const noexcept;
  /// Acquire load of the raw sequence (cheap "anything new?" check).
  [[nodiscard]] std::uint64_t sequence() const noexcept;

  [[nodiscard]] bool valid() const noexcept { return sequence_ != nullptr; }
  [[nodiscard]] std::size_t payload_size() const noexcept { return payload_size_; }

 private:
  std::uint64_t* sequence_ = nullptr;
  std::int64_t* write_time_ = nullptr;
  std::uint64_t* payload_ = nullptr;
  std::size_t payload_size_ = 0;
};

}  // namespace softgrasp::ipc
