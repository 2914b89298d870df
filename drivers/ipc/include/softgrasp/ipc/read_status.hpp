#pragma once
// What a reader learns on each read. Trivially copyable values: the
// real-time loop switches on them, nothing is thrown or allocated.

#include <cstdint>
#include <string_view>

namespace softgrasp::ipc {

enum class Status : std::uint8_t {
  /// Producer alive (heartbeat within the channel's timeout). `updated`
  /// says whether a new value was copied into the caller's buffer.
  kFresh,
  /// Producer not alive: heartbeat older than the timeout, or it closed
  /// cleanly. A consistent last value may still be delivered (`updated`).
  kStale,
  /// Producer alive but nothing to read: a latest-value slot never written,
  /// or an empty ring.
  kEmpty,
  /// Producer alive and writing: every bounded attempt overlapped a write.
  /// Nothing copied; use the previous value and read again next tick.
  kBusy,
  /// The slot was left mid-write (odd sequence) by a producer that is no
  /// longer alive (crashed or hung inside write()), or a ring's indices are
  /// inconsistent. Nothing copied, ever.
  kTorn,
  /// No segment under the name (producer not started, or removed), or one
  /// still being initialised.
  kAbsent,
  /// A segment exists but its header does not match this reader (magic,
  /// header version, kind, payload type id, layout version, size,
  /// alignment or geometry); see the reader's incompatibility().
  kIncompatible,
};

[[nodiscard]] std::string_view to_string(Status status) noexcept;

struct ReadInfo {
  Status status = Status::kAbsent;
  /// The caller's buffer now holds a consistent value that this call copied.
  bool updated = false;
  /// Failed seqlock attempts in this call (torn/overlapping copies thrown away).
  std::uint32_t retries = 0;
  /// Generation of the producer whose segment was read (0 if none).
  std::uint64_t generation = 0;
  /// Latest-value: the write count of the value (1 for the first write of
  /// this generation). Ring: the message's index + 1 in this generation.
  std::uint64_t sequence = 0;
  /// Producer clock [ns] when the value was written (0 if none).
  std::int64_t write_time_ns = 0;
  /// Reader clock minus the producer's last heartbeat [ns] (0 if none).
  std::int64_t heartbeat_age_ns = 0;
};

/// Cumulative per-reader counters (for health reporting).
struct ReaderStats {
  std::uint64_t reads = 0;
  std::uint64_t updated = 0;
  std::uint64_t fresh = 0;
  std::uint64_t stale = 0;
  std::uint64_t empty = 0;
  std::uint64_t busy = 0;
  std::uint64_t torn = 0;
  std::uint64_t absent = 0;
  std::uint64_t incompatible = 0;
  /// Seqlock attempts thrown away because they overlapped a write.
  std::uint64_t retries = 0;
  /// Times the reader (re)attached to a segment (1 after the first attach).
  std::uint64_t attaches = 0;
  /// Ring consumers: messages dropped unread at the first attach
  /// (ReaderOptions::discard_backlog_on_attach).
  std::uint64_t discarded_on_attach = 0;
};

}  // namespace softgrasp::ipc
