#include "softgrasp/ipc/latest_value_channel.hpp"

namespace softgrasp::ipc::detail {

LatestValueWriterCore::LatestValueWriterCore(const WriterOptions& options, const ExpectedLayout& layout)
    : segment_(options, layout, 0), slot_(segment_.region(), layout.payload_size), clock_(options.clock) {}

void LatestValueWriterCore::write(const void* payload) noexcept {
  const std::int64_t now = clock_();
  slot_.write(payload, now);
  segment_.count_write();
  segment_.beat(now);
}

void LatestValueWriterCore::heartbeat() noexcept { segment_.beat(clock_()); }

void LatestValueWriterCore::abandon_write_for_testing(const void* payload,
                                                      std::size_t prefix_bytes) noexcept {
  slot_.abandon_write(payload, prefix_bytes, clock_());
}

LatestValueReaderCore::LatestValueReaderCore(const ReaderOptions& options, const ExpectedLayout& layout)
    : attachment_(options, layout, ConsumerAttachment::Role::kReader),
      stale_after_ns_(options.stale_after_ns),
      max_attempts_(options.max_attempts == 0 ? 1 : options.max_attempts),
      clock_(options.clock) {
  stats_.attaches = attachment_.epoch();
}

ReadInfo LatestValueReaderCore::read(void* out, bool only_if_new) noexcept {
  const std::int64_t now = clock_();
  attachment_.refresh(now, false);
  ReadInfo info = read_attached_(out, only_if_new, now);
  // Stale or torn: perhaps a restarted producer has replaced the segment.
  // If so, read the new one in this same call.
  if ((info.status == Status::kStale || info.status == Status::kTorn) && attachment_.refresh(now, true)) {
    info = read_attached_(out, only_if_new, now);
  }
  count_(info);
  return info;
}

ReadInfo LatestValueReaderCore::read_attached_(void* out, bool only_if_new, std::int64_t now_ns) noexcept {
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
  if (slot_epoch_ != attachment_.epoch()) {
    slot_ = SeqlockSlot(attachment_.region(), attachment_.header().payload_size);
    slot_epoch_ = attachment_.epoch();
    last_sequence_ = 0;  // sequences restart with each generation
    last_write_time_ns_ = 0;
  }
  info.generation = attachment_.generation();
  const auto live = attachment_.liveness(now_ns, stale_after_ns_);
  info.heartbeat_age_ns = live.heartbeat_age_ns;
  const Status if_value = live.alive ? Status::kFresh : Status::kStale;

  if (only_if_new && last_sequence_ != 0 && slot_.sequence() == last_sequence_) {
    info.status = if_value;
    info.sequence = last_sequence_ / 2;
    info.write_time_ns = last_write_time_ns_;
    return info;
  }
  // A dead producer will not finish its write: one attempt is enough.
  const SlotRead r = slot_.read(out, live.alive ? max_attempts_ : 1);
  switch (r.outcome) {
    case SlotOutcome::kOk:
      info.status = if_value;
      info.updated = true;
      info.retries = r.attempts - 1;
      info.sequence = r.sequence / 2;
      info.write_time_ns = r.write_time_ns;
      last_sequence_ = r.sequence;
      last_write_time_ns_ = r.write_time_ns;
      break;
    case SlotOutcome::kEmpty:
      info.status = live.alive ? Status::kEmpty : Status::kStale;
      break;
    case SlotOutcome::kWriteInProgress:
      // Odd sequence: a live producer is inside write() (busy); a dead or
      // hung one left the slot half-written (torn) and never will finish.
      info.status = live.alive ? Status::kBusy : Status::kTorn;
      info.retries = r.attempts;
      break;
    case SlotOutcome::kChanged:
      info.status = Status::kBusy;
      info.retries = r.attempts;
      break;
  }
  return info;
}

void LatestValueReaderCore::count_(const ReadInfo& info) noexcept {
  ++stats_.reads;
  stats_.retries += info.retries;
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
}

}  // namespace softgrasp::ipc::detail
