#include "softgrasp/ipc/consumer_attachment.hpp"

#include <sys/stat.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <string>

#include "softgrasp/ipc/atomic_word.hpp"
#include "softgrasp/ipc/errors.hpp"
#include "softgrasp/ipc/segment_name.hpp"

namespace softgrasp::ipc {

using detail::load;

namespace {
/// How long a file under the name may stay shorter than the header or
/// unpublished (magic 0) before it is reported as junk: a producer goes
/// from create to publish in microseconds, but may be descheduled between.
constexpr std::int64_t kPublishGraceNs = 1'000'000'000;
}  // namespace

ConsumerAttachment::ConsumerAttachment(const ReaderOptions& options, const ExpectedLayout& layout, Role role)
    : name_(options.name), layout_(layout), role_(role), reattach_interval_ns_(options.reattach_interval_ns) {
  validate_segment_name(name_);
  try_attach_(options.clock());
  if (conflict_) {
    throw ChannelConflictError("ipc channel '" + name_ +
                               "' already has a live consumer (a ring has exactly one)");
  }
  // Absent is normal at setup (the producer may start later); anything else
  // that stopped the attach is a setup error (permissions, fd limits, ...).
  if (state_ == AttachState::kAbsent && last_error_.error_number != 0 && last_error_.error_number != ENOENT) {
    throw SystemError(name_, last_error_.call, last_error_.error_number);
  }
}

bool ConsumerAttachment::refresh(std::int64_t now_ns, bool suspect) noexcept {
  bool superseded = false;
  if (state_ == AttachState::kAttached) {
    superseded = load(header().superseded, std::memory_order_acquire) != 0 && !superseded_checked_;
    if (!superseded && !suspect) return false;
  }
  // A superseded flag earns one immediate check; after that (e.g. the new
  // segment is not readable by us) checks are rate-limited like the rest.
  if (!superseded && now_ns - last_check_ns_ < reattach_interval_ns_) return false;
  if (superseded) superseded_checked_ = true;
  const Attempt a = try_attach_(now_ns);
  return a == Attempt::kAttached || a == Attempt::kDetached;
}

ConsumerAttachment::Attempt ConsumerAttachment::try_attach_(std::int64_t now_ns) noexcept {
  last_check_ns_ = now_ns;
  conflict_ = false;
  const auto access = role_ == Role::kReader ? ShmSegment::Access::kReadOnly : ShmSegment::Access::kReadWrite;
  auto opened = ShmSegment::open(name_.c_str(), access);
  if (!opened && opened.error().error_number != ENOENT) {
    // shm_open refuses a symbolic link (ELOOP), and for read-write a
    // directory: something that is not a segment sits there.
    const mode_t type = file_type_at(name_.c_str());
    if (type != 0 && type != S_IFREG) {
      return reject_(Incompatibility{HeaderField::kFileType, S_IFREG, type}, std::nullopt);
    }
  }
  if (!opened) {
    last_error_ = opened.error();
    if (last_error_.error_number == ENOENT && state_ != AttachState::kAbsent) {
      detach_(AttachState::kAbsent);  // name removed: the producer is gone for good
      return Attempt::kDetached;
    }
    return last_error_.error_number == ENOENT ? Attempt::kNoChange : Attempt::kFailed;
  }
  ShmSegment& candidate = *opened;
  if (state_ == AttachState::kAttached && candidate.id() == segment_.id()) {
    last_error_ = {};
    return Attempt::kNoChange;  // same producer, merely stale
  }
  if (state_ == AttachState::kIncompatible && candidate.id() == rejected_id_) return Attempt::kNoChange;
  if (candidate.file_type() != S_IFREG) {
    return reject_(Incompatibility{HeaderField::kFileType, S_IFREG, candidate.file_type()}, candidate.id());
  }
  // A producer between create and publish: size or magic not set yet. Past
  // the grace period the same file is junk (or its producer died starting);
  // it stays under watch (no rejected_id_), in case it is published late.
  const auto unpublished = [&]() -> Attempt {
    if (candidate.id() != unpublished_id_) {
      unpublished_id_ = candidate.id();
      unpublished_since_ns_ = now_ns;
    }
    if (now_ns - unpublished_since_ns_ < kPublishGraceNs) return Attempt::kNoChange;
    return reject_(Incompatibility{HeaderField::kUnpublished, kHeaderSize, candidate.file_size()},
                   std::nullopt);
  };
  if (candidate.file_size() < kHeaderSize) return unpublished();
  if (auto mapped = candidate.map(kHeaderSize); !mapped) {
    last_error_ = mapped.error();
    return Attempt::kFailed;
  }
  const auto* h = reinterpret_cast<const ChannelHeader*>(candidate.data());
  if (load(h->magic, std::memory_order_acquire) == 0) return unpublished();
  if (auto bad = check_header(*h, layout_, candidate.file_size())) return reject_(*bad, candidate.id());
  const std::size_t segment_size = h->segment_size;  // `h` dies with the header-only mapping
  if (auto mapped = candidate.map(segment_size); !mapped) {
    last_error_ = mapped.error();
    return Attempt::kFailed;
  }
  if (role_ == Role::kExclusiveConsumer) {
    auto locked = candidate.try_lock_byte(kConsumerLockByte);
    if (!locked) {
      last_error_ = locked.error();
      return Attempt::kFailed;
    }
    if (!*locked) {
      conflict_ = true;
      last_error_ = OsError{"fcntl(F_OFD_SETLK) consumer lock", EBUSY};
      return Attempt::kFailed;
    }
  }
  segment_ = std::move(candidate);  // unmaps and closes the previous segment
  state_ = AttachState::kAttached;
  incompatibility_.reset();
  last_error_ = {};
  superseded_checked_ = false;
  ++epoch_;
  return Attempt::kAttached;
}

ConsumerAttachment::Attempt ConsumerAttachment::reject_(const Incompatibility& why,
                                                        std::optional<FileId> id) noexcept {
  last_error_ = {};
  if (id) rejected_id_ = *id;
  const bool same = state_ == AttachState::kIncompatible && incompatibility_ &&
                    incompatibility_->field == why.field && incompatibility_->expected == why.expected &&
                    incompatibility_->found == why.found;
  incompatibility_ = why;
  if (same) return Attempt::kNoChange;
  detach_(AttachState::kIncompatible);
  return Attempt::kDetached;
}

void ConsumerAttachment::detach_(AttachState next) noexcept {
  segment_.reset();
  state_ = next;
  if (next != AttachState::kIncompatible) incompatibility_.reset();
}

ConsumerAttachment::Liveness ConsumerAttachment::liveness(std::int64_t now_ns,
                                                          std::int64_t stale_after_ns) const noexcept {
  const ChannelHeader& h = header();
  const std::int64_t beat = load(h.heartbeat_ns, std::memory_order_relaxed);
  const bool closed = load(h.closed, std::memory_order_relaxed) != 0;
  Liveness l;
  l.heartbeat_age_ns = now_ns > beat ? now_ns - beat : 0;
  l.alive = !closed && l.heartbeat_age_ns <= stale_after_ns;
  return l;
}

std::uint64_t ConsumerAttachment::generation() const noexcept {
  return state_ == AttachState::kAttached ? header().generation : 0;
}

int ConsumerAttachment::producer_pid() const noexcept {
  return state_ == AttachState::kAttached ? header().producer_pid : 0;
}

std::string ConsumerAttachment::status_message() const {
  std::string m = "ipc channel '" + name_ + "': ";
  switch (state_) {
    case AttachState::kAttached:
      m += "attached, producer generation " + std::to_string(generation()) + " (pid " +
           std::to_string(producer_pid()) + ")";
      if (load(header().closed, std::memory_order_relaxed) != 0) m += ", closed";
      break;
    case AttachState::kAbsent:
      m += "absent";
      break;
    case AttachState::kIncompatible:
      m += "incompatible: " + (incompatibility_ ? describe(*incompatibility_) : std::string("?"));
      break;
  }
  if (conflict_) {
    m += "; another consumer holds the ring";
  } else if (last_error_.error_number != 0) {
    m += std::string("; last attach: ") + last_error_.call + ": " + std::strerror(last_error_.error_number);
  }
  return m;
}

}  // namespace softgrasp::ipc
