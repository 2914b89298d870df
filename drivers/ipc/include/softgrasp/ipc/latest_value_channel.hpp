#pragma once
// Latest-value channels: one producer publishes the newest T, any number of
// readers poll it. Nothing queues; a reader that misses values just sees
// the newest one (the camera and arm-state channels).
//
//   // driver (producer), setup:
//   WriterOptions w(segment_name("cell1", "arm_state"));
//   w.group = "softgrasp";
//   LatestValueWriter<ArmState> out(w);
//   // each cycle:
//   out.write(state);                  // noexcept, no allocation
//
//   // daemon (reader), setup:
//   ReaderOptions r(segment_name("cell1", "arm_state"));
//   r.stale_after_ns = 10'000'000;     // arm at 1 kHz: 10 missed cycles
//   LatestValueReader<ArmState> in(r);
//   // each tick:
//   ReadInfo info = in.read();         // never blocks, throws or allocates
//   const ArmState& arm = in.value();  // last consistent value (kept on kBusy)
//   switch (info.status) { case Status::kFresh: ...; case Status::kStale: hold(); ... }
//
// The typed classes only add compile-time payload checks; the work is done
// by the byte-level cores below (one compiled copy for all payloads).

#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <type_traits>

#include "softgrasp/ipc/channel_options.hpp"
#include "softgrasp/ipc/consumer_attachment.hpp"
#include "softgrasp/ipc/payload_traits.hpp"
#include "softgrasp/ipc/producer_segment.hpp"
#include "softgrasp/ipc/read_status.hpp"
#include "softgrasp/ipc/seqlock_slot.hpp"

namespace softgrasp::ipc {

namespace detail {

class LatestValueWriterCore {
 public:
  LatestValueWriterCore(const WriterOptions& options, const ExpectedLayout& layout);

  void write(const void* payload) noexcept;
  void heartbeat() noexcept;
  void abandon_write_for_testing(const void* payload, std::size_t prefix_bytes) noexcept;

  [[nodiscard]] const ProducerSegment& segment() const noexcept { return segment_; }

 private:
  ProducerSegment segment_;
  SeqlockSlot slot_;
  ClockFn clock_;
};

class LatestValueReaderCore {
 public:
  LatestValueReaderCore(const ReaderOptions& options, const ExpectedLayout& layout);

  /// only_if_new: skip the copy when the sequence equals the last one this
  /// reader delivered (status still reported, updated = false).
  [[nodiscard]] ReadInfo read(void* out, bool only_if_new) noexcept;

  [[nodiscard]] const ConsumerAttachment& attachment() const noexcept { return attachment_; }
  [[nodiscard]] const ReaderStats& stats() const noexcept { return stats_; }

 private:
  ReadInfo read_attached_(void* out, bool only_if_new, std::int64_t now_ns) noexcept;
  void count_(const ReadInfo& info) noexcept;

  ConsumerAttachment attachment_;
  SeqlockSlot slot_;
  std::uint64_t slot_epoch_ = 0;
  std::uint64_t last_sequence_ = 0;  // raw sequence last delivered (0: none)
  std::int64_t last_write_time_ns_ = 0;
  std::int64_t stale_after_ns_;
  std::uint32_t max_attempts_;
  ClockFn clock_;
  ReaderStats stats_{};
};

}  // namespace detail

template <class T>
class LatestValueWriter {
  using Traits = PayloadTraits<T>;

 public:
  /// Creates (replacing) the segment; see ProducerSegment for what throws.
  explicit LatestValueWriter(const WriterOptions& options)
      : core_(options, Traits::layout(ChannelKind::kLatestValue)) {}

  /// Publishes `value`, stamps its write time and the heartbeat.
  void write(const T& value) noexcept { core_.write(&value); }
  /// Heartbeat only: "alive, nothing new". Call it when a cycle produced no
  /// value but the driver is healthy; never call it when it is not.
  void heartbeat() noexcept { core_.heartbeat(); }

  [[nodiscard]] std::uint64_t generation() const noexcept { return core_.segment().generation(); }
  [[nodiscard]] const std::string& name() const noexcept { return core_.segment().name(); }

  /// Test hook: begins a write and stops after `prefix_bytes` of the
  /// payload, leaving the slot odd exactly as a crash inside write() would.
  void abandon_write_for_testing(const T& value, std::size_t prefix_bytes) noexcept {
    core_.abandon_write_for_testing(&value, prefix_bytes);
  }

 private:
  detail::LatestValueWriterCore core_;
};

template <class T>
class LatestValueReader {
  using Traits = PayloadTraits<T>;
  static_assert(std::is_default_constructible_v<T>, "the reader keeps value-initialised copies of T");

 public:
  /// Never throws for an absent or incompatible segment (reported by
  /// read()); throws SystemError for other setup failures (e.g. EACCES).
  /// Allocates the two value buffers here, never afterwards.
  explicit LatestValueReader(const ReaderOptions& options)
      : core_(options, Traits::layout(ChannelKind::kLatestValue)), buffers_(std::make_unique<T[]>(2)) {}

  /// Polls the channel. If a consistent new value was copied (updated),
  /// value() now returns it; otherwise value() still returns the previous
  /// consistent value. Double-buffered: a torn attempt is copied into the
  /// spare buffer, so it can never clobber value().
  [[nodiscard]] ReadInfo read() noexcept { return read_(false); }
  /// As read(), but skips the copy when the producer has not written since
  /// the last value this reader delivered: the cheap per-tick poll of a
  /// producer slower than the loop (the copy is the cost for big payloads).
  [[nodiscard]] ReadInfo read_if_new() noexcept { return read_(true); }

  /// The last consistent value delivered (value-initialised before the
  /// first). The reference stays valid, but its referent may change at the
  /// next read(): copy out what must outlive it.
  [[nodiscard]] const T& value() const noexcept { return buffers_[current_]; }

  /// Copies straight into a caller buffer (no double buffering): `out` is
  /// unspecified unless the result says updated. For callers that manage
  /// their own buffers; value() is not affected. Do not mix with
  /// read_if_new(): a value delivered here counts as delivered there.
  [[nodiscard]] ReadInfo read_into(T& out) noexcept { return core_.read(&out, false); }

  [[nodiscard]] AttachState attach_state() const noexcept { return core_.attachment().state(); }
  [[nodiscard]] const std::optional<Incompatibility>& incompatibility() const noexcept {
    return core_.attachment().incompatibility();
  }
  [[nodiscard]] std::uint64_t generation() const noexcept { return core_.attachment().generation(); }
  [[nodiscard]] int producer_pid() const noexcept { return core_.attachment().producer_pid(); }
  [[nodiscard]] const ReaderStats& stats() const noexcept { return core_.stats(); }
  /// For logs (allocates): state, producer, and the incompatibility if any.
  [[nodiscard]] std::string status_message() const { return core_.attachment().status_message(); }
  /// The attachment itself: its name, last failed attach (call, errno).
  [[nodiscard]] const ConsumerAttachment& attachment() const noexcept { return core_.attachment(); }

 private:
  ReadInfo read_(bool only_if_new) noexcept {
    const ReadInfo info = core_.read(&buffers_[1 - current_], only_if_new);
    if (info.updated) current_ = 1 - current_;
    return info;
  }

  detail::LatestValueReaderCore core_;
  std::unique_ptr<T[]> buffers_;
  std::size_t current_ = 0;
};

}  // namespace softgrasp::ipc
