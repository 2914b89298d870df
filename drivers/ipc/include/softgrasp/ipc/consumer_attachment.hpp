#pragma once
// A reader's hold on a channel segment that producers may replace at any
// time: open by name, validate the header, and re-attach when the producer
// restarts, all without blocking, throwing or allocating after construction.
//
// When is the name re-checked (shm_open + fstat, compare the inode)?
//  - never while attached to a live producer (the fast path is one relaxed
//    load of `superseded` plus the heartbeat);
//  - immediately (once) when the mapped header says `superseded`;
//  - while absent / incompatible, or when the caller saw stale / torn: at
//    most once per ReaderOptions::reattach_interval_ns.
// Something under the name that is not a channel (a directory, FIFO or
// symbolic link; a file that never got a header past a start-up grace of
// 1 s; a header of another layout) is kIncompatible, with the reason in
// incompatibility().
// A segment that changed identity is mapped (read-only for readers,
// read-write + consumer lock for a ring consumer), validated, and swapped in.

#include <cstdint>
#include <optional>
#include <string>

#include "softgrasp/core/error.hpp"
#include "softgrasp/ipc/channel_header.hpp"
#include "softgrasp/ipc/channel_options.hpp"
#include "softgrasp/ipc/shm_segment.hpp"

namespace softgrasp::ipc {

enum class AttachState : std::uint8_t { kAttached, kAbsent, kIncompatible };

class ConsumerAttachment {
 public:
  enum class Role : std::uint8_t {
    kReader,             ///< read-only mapping; any number of them
    kExclusiveConsumer,  ///< read-write mapping + consumer lock (ring)
  };

  /// Attempts a first attach. An absent segment is not an error (the
  /// producer may start later); an incompatible one is reported by state().
  /// Throws core::InputError (bad name), SystemError (e.g. shm_open EACCES) and,
  /// for kExclusiveConsumer, ChannelConflictError if another consumer holds
  /// the channel.
  ConsumerAttachment(const ReaderOptions& options, const ExpectedLayout& layout, Role role);
  ConsumerAttachment(const ConsumerAttachment&) = delete;
  ConsumerAttachment& operator=(const ConsumerAttachment&) = delete;
  ConsumerAttachment(ConsumerAttachment&&) noexcept = default;
  ConsumerAttachment& operator=(ConsumerAttachment&&) noexcept = delete;
  ~ConsumerAttachment() = default;

  /// Re-checks the name if due (see above); `suspect` = the caller saw the
  /// producer stale or a torn slot. Returns true if the attachment changed
  /// (new segment, or detached). Never throws or allocates.
  bool refresh(std::int64_t now_ns, bool suspect) noexcept;

  struct Liveness {
    bool alive = false;
    std::int64_t heartbeat_age_ns = 0;
  };
  /// Producer heartbeat vs now; not alive if closed. Requires kAttached.
  [[nodiscard]] Liveness liveness(std::int64_t now_ns, std::int64_t stale_after_ns) const noexcept;

  [[nodiscard]] AttachState state() const noexcept { return state_; }
  [[nodiscard]] const ChannelHeader& header() const noexcept {
    return *reinterpret_cast<const ChannelHeader*>(segment_.data());
  }
  [[nodiscard]] std::byte* region() const noexcept { return segment_.data() + kHeaderSize; }
  [[nodiscard]] std::uint64_t generation() const noexcept;
  [[nodiscard]] int producer_pid() const noexcept;
  /// Incremented on every successful attach: views into region() built
  /// for an older epoch must be rebuilt.
  [[nodiscard]] std::uint64_t epoch() const noexcept { return epoch_; }
  /// Set while state() == kIncompatible.
  [[nodiscard]] const std::optional<Incompatibility>& incompatibility() const noexcept {
    return incompatibility_;
  }
  /// errno and call of the last failed attach attempt (0 / "" if none).
  [[nodiscard]] int last_error() const noexcept { return last_error_.error_number; }
  [[nodiscard]] const char* last_error_call() const noexcept { return last_error_.call; }
  [[nodiscard]] const std::string& name() const noexcept { return name_; }

  /// Human-readable state for logs, e.g. "ipc channel '/softgrasp.c.arm':
  /// incompatible: payload_layout_version: expected 1, found 2". Allocates.
  [[nodiscard]] std::string status_message() const;

 private:
  enum class Attempt : std::uint8_t { kNoChange, kAttached, kDetached, kFailed };
  Attempt try_attach_(std::int64_t now_ns) noexcept;
  void detach_(AttachState next) noexcept;
  /// Reports `why` as kIncompatible; `id`: the file not to re-map until it changes.
  Attempt reject_(const Incompatibility& why, std::optional<FileId> id) noexcept;

  std::string name_;
  ExpectedLayout layout_;
  Role role_;
  std::int64_t reattach_interval_ns_;
  ShmSegment segment_;
  AttachState state_ = AttachState::kAbsent;
  std::optional<Incompatibility> incompatibility_;
  FileId rejected_id_{};                   // last incompatible segment, not re-mapped until it changes
  FileId unpublished_id_{};                // a file seen shorter than the header or with magic 0 ...
  std::int64_t unpublished_since_ns_ = 0;  // ... since then
  OsError last_error_{};
  bool conflict_ = false;            // last attempt found another consumer holding the lock
  bool superseded_checked_ = false;  // the immediate check for `superseded` was made
  std::int64_t last_check_ns_ = 0;
  std::uint64_t epoch_ = 0;
};

}  // namespace softgrasp::ipc
