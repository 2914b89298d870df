#include "softgrasp/ipc/ring_channel.hpp"

namespace softgrasp::ipc::detail {

RingWriterCore::RingWriterCore(const WriterOptions& options, const ExpectedLayout& layout)
    : segment_(options, layout, options.ring_capacity),
      ring_(segment_.region(), options.ring_capacity, layout.payload_size, layout.payload_align),
      clock_(options.clock) {}

bool RingWriterCore::push(const void* payload) noexcept {
  const std::int64_t now = clock_();
  const bool accepted = ring_.try_push(payload, now);
  if (accepted) segment_.count_write();
  segment_.beat(now);  // alive either way; a full ring is the consumer's problem
  return accepted;
}

void RingWriterCore::heartbeat() noexcept { segment_.beat(clock_()); }

RingReaderCore::RingReaderCore(const ReaderOptions& options, const ExpectedLayout& layout)
    : attachment_(options, layout, ConsumerAttachment::Role::kExclusiveConsumer),
      discard_on_first_attach_(options.discard_backlog_on_attach),
      started_ns_(options.clock()),
      stale_after_ns_(options.stale_after_ns),
      clock_(options.clock) {
  sync_view_();  // attached already: drop what predates this consumer now
  stats_.attaches = attachment_.epoch();
}

void RingReaderCore::sync_view_() noexcept {
  if (attachment_.state() != AttachState::kAttached || ring_epoch_ == attachment_.epoch()) return;
  const ChannelHeader& h = attachment_.header();
  ring_ = SpscRing(attachment_.region(), h.ring_capacity, h.payload_size, h.payload_align);
  ring_epoch_ = attachment_.epoch();
  // What a predecessor left unread (e.g. the moves queued while an arm
  // driver was down) was meant for another time: never hand it on.
  if (!attached_before_ && discard_on_first_attach_)
    stats_.discarded_on_attach += ring_.discard_older_than(started_ns_);
  attached_before_ = true;
}

ReadInfo RingReaderCore::pop(void* out) noexcept {
  const std::int64_t now = clock_();
  attachment_.refresh(now, false);
  ReadInfo info = pop_attached_(out, now);
  // Nothing left from a dead producer, or broken indices: look for a
  // restarted producer's new segment and read from it right away.
  const bool drained_stale = info.status == Status::kStale && !info.updated;
  if ((drained_stale || info.status == Status::kTorn) && attachment_.refresh(now, true)) {
    info = pop_attached_(out, now);
  }
  ++stats_.reads;
  if (info.updated) ++stats_.updated;
  switch (info.status) {
    case Status::kFresh:
      ++stats_.fresh;
      break;
    case Status::kStale:
      ++stats_.stale;
      break;
    case Status::kEmpty:
      ++stats_.empty;
      break;
    case Status::kBusy:
      ++stats_.busy;
      break;
    case Status::kTorn:
      ++stats_.torn;
      break;
    case Status::kAbsent:
      ++stats_.absent;
      break;
    case Status::kIncompatible:
      ++stats_.incompatible;
      break;
  }
  stats_.attaches = attachment_.epoch();
  return info;
}

ReadInfo RingReaderCore::pop_attached_(void* out, std::int64_t now_ns) noexcept {
  ReadInfo info;
  switch (attachment_.state()) {
    case AttachState::kAbsent:
      info.status = Status::kAbsent;
      return info;
    case AttachState::kIncompatible:
      info.status = Status::kIncompatible;
      return info;
    case AttachState::kAttached:
      break;
  }
  sync_view_();
  info.generation = attachment_.generation();
  const auto live = attachment_.liveness(now_ns, stale_after_ns_);
  info.heartbeat_age_ns = live.heartbeat_age_ns;
  const RingPop p = ring_.try_pop(out);
  switch (p.outcome) {
    case PopOutcome::kOk:
      info.status = live.alive ? Status::kFresh : Status::kStale;
      info.updated = true;
      info.sequence = p.index + 1;
      info.write_time_ns = p.write_time_ns;
      break;
    case PopOutcome::kEmpty:
      info.status = live.alive ? Status::kEmpty : Status::kStale;
      break;
    case PopOutcome::kInconsistent:
      info.status = Status::kTorn;
      break;
  }
  return info;
}

std::uint64_t RingReaderCore::discard_backlog() noexcept {
  sync_view_();
  return attachment_.state() == AttachState::kAttached ? ring_.discard_all() : 0;
}

std::uint64_t RingReaderCore::backlog() noexcept {
  sync_view_();
  return attachment_.state() == AttachState::kAttached ? ring_.backlog() : 0;
}

std::uint64_t RingReaderCore::dropped() noexcept {
  sync_view_();
  return attachment_.state() == AttachState::kAttached ? ring_.dropped() : 0;
}

}  // namespace softgrasp::ipc::detail
