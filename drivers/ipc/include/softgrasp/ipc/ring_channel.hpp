#pragma once
// Ring channels: a bounded FIFO from one producer to one consumer, for
// messages that must not be coalesced (gripper commands: daemon -> arm).
//
//   // daemon (producer), setup:
//   WriterOptions w(segment_name("cell1", "gripper_command"));
//   w.group = "softgrasp";
//   w.ring_capacity = 64;
//   RingWriter<GripperCommand> cmd(w);
//   // each tick:
//   if (!cmd.push(command)) fault("arm driver not consuming commands");
//
//   // arm driver (consumer), setup:
//   RingReader<GripperCommand> cmd_in(ReaderOptions(segment_name("cell1", "gripper_command")));
//   // each cycle:
//   GripperCommand c;
//   while (true) {
//     ReadInfo r = cmd_in.pop(c);
//     if (!r.updated) break;        // kEmpty / kStale / kAbsent / ...
//     apply(c);                      // de-duplicate by c.sequence after a producer restart
//   (the commands queued before this consumer started are dropped unread)
//   }
//
// Overflow is drop-newest with a counter (spsc_ring.hpp says why).

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>

#include "softgrasp/core/error.hpp"
#include "softgrasp/ipc/channel_options.hpp"
#include "softgrasp/ipc/consumer_attachment.hpp"
#include "softgrasp/ipc/payload_traits.hpp"
#include "softgrasp/ipc/producer_segment.hpp"
#include "softgrasp/ipc/read_status.hpp"
#include "softgrasp/ipc/spsc_ring.hpp"

namespace softgrasp::ipc {

namespace detail {

class RingWriterCore {
 public:
  RingWriterCore(const WriterOptions& options, const ExpectedLayout& layout);

  [[nodiscard]] bool push(const void* payload) noexcept;
  void heartbeat() noexcept;

  [[nodiscard]] const ProducerSegment& segment() const noexcept { return segment_; }
  [[nodiscard]] std::uint64_t dropped() const noexcept { return ring_.dropped(); }
  [[nodiscard]] std::uint32_t capacity() const noexcept { return ring_.capacity(); }

 private:
  ProducerSegment segment_;
  SpscRing ring_;
  ClockFn clock_;
};

class RingReaderCore {
 public:
  RingReaderCore(const ReaderOptions& options, const ExpectedLayout& layout);

  [[nodiscard]] ReadInfo pop(void* out) noexcept;
  std::uint64_t discard_backlog() noexcept;
  [[nodiscard]] std::uint64_t backlog() noexcept;
  [[nodiscard]] std::uint64_t dropped() noexcept;

  [[nodiscard]] const ConsumerAttachment& attachment() const noexcept { return attachment_; }
  [[nodiscard]] const ReaderStats& stats() const noexcept { return stats_; }

 private:
  ReadInfo pop_attached_(void* out, std::int64_t now_ns) noexcept;
  void sync_view_() noexcept;

  ConsumerAttachment attachment_;
  SpscRing ring_;
  std::uint64_t ring_epoch_ = 0;
  bool discard_on_first_attach_;
  bool attached_before_ = false;
  std::int64_t started_ns_;  ///< what was written before this is a predecessor's
  std::int64_t stale_after_ns_;
  ClockFn clock_;
  ReaderStats stats_{};
};

}  // namespace detail

template <class T>
class RingWriter {
  using Traits = PayloadTraits<T>;

 public:
  /// Throws core::InputError for a capacity that is not a power of two in
  /// [1, 65536]; otherwise as LatestValueWriter.
  explicit RingWriter(const WriterOptions& options)
      : core_(options, Traits::layout(ChannelKind::kSpscRing)) {}

  /// Enqueues a copy and beats the heartbeat. False when the ring is full:
  /// the message is dropped (and counted), nothing blocks.
  [[nodiscard]] bool push(const T& message) noexcept { return core_.push(&message); }
  void heartbeat() noexcept { core_.heartbeat(); }

  /// Messages refused because the ring was full, since creation.
  [[nodiscard]] std::uint64_t dropped() const noexcept { return core_.dropped(); }
  [[nodiscard]] std::uint32_t capacity() const noexcept { return core_.capacity(); }
  [[nodiscard]] std::uint64_t generation() const noexcept { return core_.segment().generation(); }
  [[nodiscard]] const std::string& name() const noexcept { return core_.segment().name(); }

 private:
  detail::RingWriterCore core_;
};

template <class T>
class RingReader {
  using Traits = PayloadTraits<T>;

 public:
  /// The single consumer: throws ChannelConflictError if another live
  /// consumer holds the channel. Absent/incompatible are reported by pop().
  /// On its first attach it drops what was queued before it was created
  /// (by write time: a dead predecessor's backlog; ReaderOptions::
  /// discard_backlog_on_attach, counted in stats().discarded_on_attach);
  /// what is pushed after, and a later producer restart, are read in full.
  explicit RingReader(const ReaderOptions& options)
      : core_(options, Traits::layout(ChannelKind::kSpscRing)) {}

  /// Takes the oldest unread message into `out` (updated = true; status
  /// kFresh, or kStale if the producer has since died). Otherwise
  /// kEmpty / kStale / kAbsent / kIncompatible / kTorn and `out` untouched.
  [[nodiscard]] ReadInfo pop(T& out) noexcept { return core_.pop(&out); }
  /// Drops everything queued (e.g. on start-up, to ignore commands issued
  /// before this consumer existed); returns how many.
  std::uint64_t discard_backlog() noexcept { return core_.discard_backlog(); }
  [[nodiscard]] std::uint64_t backlog() noexcept { return core_.backlog(); }
  /// The producer's drop counter (messages refused because full).
  [[nodiscard]] std::uint64_t dropped() noexcept { return core_.dropped(); }

  [[nodiscard]] AttachState attach_state() const noexcept { return core_.attachment().state(); }
  [[nodiscard]] const std::optional<Incompatibility>& incompatibility() const noexcept {
    return core_.attachment().incompatibility();
  }
  [[nodiscard]] std::uint64_t generation() const noexcept { return core_.attachment().generation(); }
  [[nodiscard]] const ReaderStats& stats() const noexcept { return core_.stats(); }
  [[nodiscard]] std::string status_message() const { return core_.attachment().status_message(); }

 private:
  detail::RingReaderCore core_;
};

}  // namespace softgrasp::ipc
