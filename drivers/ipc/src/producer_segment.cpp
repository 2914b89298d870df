#include "softgrasp/ipc/producer_segment.hpp"

#include <grp.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cstring>
#include <optional>
#include <string>
#include <vector>

#include "softgrasp/core/error.hpp"
#include "softgrasp/ipc/atomic_word.hpp"
#include "softgrasp/ipc/errors.hpp"
#include "softgrasp/ipc/segment_name.hpp"
#include "softgrasp/ipc/spsc_ring.hpp"

namespace softgrasp::ipc {

using detail::load;
using detail::store;

namespace {

constexpr int kMaxCreateAttempts = 8;

std::optional<gid_t> resolve_group(const std::string& group, const std::string& channel) {
  if (group.empty()) return std::nullopt;
  if (std::all_of(group.begin(), group.end(), [](char c) { return c >= '0' && c <= '9'; })) {
    return static_cast<gid_t>(std::stoul(group));
  }
  const long hint = sysconf(_SC_GETGR_R_SIZE_MAX);
  std::vector<char> buffer(hint > 0 ? static_cast<std::size_t>(hint) : 4096);
  struct group entry {};
  struct group* found = nullptr;
  int rc = 0;
  while ((rc = getgrnam_r(group.c_str(), &entry, buffer.data(), buffer.size(), &found)) == ERANGE &&
         buffer.size() < (1u << 20)) {
    buffer.resize(buffer.size() * 2);
  }
  if (rc != 0) throw SystemError(channel, "getgrnam_r(\"" + group + "\")", rc);
  if (found == nullptr) {
    throw core::InputError("ipc channel '" + channel + "': group '" + group + "' does not exist");
  }
  return found->gr_gid;
}

/// Something that is not a segment sits under the name (a directory, a
/// symbolic link, a FIFO): the producer must not remove another's file, and
/// a restart cannot fix it, so it is a conflict for the operator to clear.
[[noreturn]] void throw_not_a_segment(const std::string& channel, mode_t type) {
  throw ChannelConflictError("ipc channel '" + channel + "': /dev/shm" + channel + " is " +
                             file_type_name(type) +
                             ", not a shared-memory segment; remove it (the channel needs the name)");
}

[[noreturn]] void throw_os(const std::string& channel, const OsError& e) {
  throw SystemError(channel, e.call, e.error_number);
}

// Identity fields of a previous producer's header, if it is one we can read.
struct Previous {
  std::uint64_t generation = 0;
  std::int32_t pid = 0;
  bool ours = false;  // magic + header version known: superseded may be set
};

Previous inspect(ShmSegment& old) noexcept {
  Previous p;
  if (old.file_size() < kHeaderSize || !old.map(kHeaderSize)) return p;
  const auto& h = *reinterpret_cast<const ChannelHeader*>(old.data());
  if (load(h.magic, std::memory_order_acquire) != kChannelMagic || h.header_version != kChannelHeaderVersion)
    return p;
  p.generation = h.generation;
  p.pid = h.producer_pid;
  p.ours = true;
  return p;
}

}  // namespace

ProducerSegment::ProducerSegment(const WriterOptions& options, const ExpectedLayout& layout,
                                 std::uint32_t ring_capacity)
    : name_(options.name), unlink_on_close_(options.unlink_on_close) {
  validate_segment_name(name_);
  if (layout.kind == ChannelKind::kSpscRing && !RingLayout::valid_capacity(ring_capacity)) {
    throw core::InputError("ipc channel '" + name_ + "': ring_capacity " + std::to_string(ring_capacity) +
                           " is not a power of two in [1, " + std::to_string(RingLayout::kMaxCapacity) + "]");
  }
  if (layout.kind == ChannelKind::kLatestValue) ring_capacity = 0;
  const std::optional<gid_t> gid = resolve_group(options.group, name_);
  const std::uint64_t segment_size =
      kHeaderSize + region_size_for(layout.kind, layout.payload_size, layout.payload_align, ring_capacity);

  ShmSegment old;
  Previous previous;
  for (int attempt = 0;; ++attempt) {
    if (attempt == kMaxCreateAttempts) {
      throw ChannelConflictError("ipc channel '" + name_ +
                                 "': another process keeps re-creating the segment; is a second producer "
                                 "starting?");
    }
    // 1. Whoever is there now: a live producer keeps its OFD lock on byte 0.
    auto existing = ShmSegment::open(name_.c_str(), ShmSegment::Access::kReadWrite);
    if (!existing && existing.error().error_number != ENOENT) {
      // shm_open refuses a directory (EINVAL / EISDIR) and a symbolic link
      // (ELOOP): say what is there rather than the errno.
      const mode_t type = file_type_at(name_.c_str());
      if (type != 0 && type != S_IFREG) throw_not_a_segment(name_, type);
    }
    if (existing && existing->file_type() != S_IFREG) throw_not_a_segment(name_, existing->file_type());
    if (existing) {
      old = std::move(*existing);
      auto locked = old.try_lock_byte(kProducerLockByte);
      if (!locked) throw_os(name_, locked.error());
      if (!*locked) {
        previous = inspect(old);
        throw ChannelConflictError(
            "ipc channel '" + name_ + "' already has a live producer" +
            (previous.ours ? " (pid " + std::to_string(previous.pid) + ")" : std::string()));
      }
      previous = inspect(old);
      if (shm_unlink(name_.c_str()) != 0 && errno != ENOENT) throw SystemError(name_, "shm_unlink", errno);
    } else if (existing.error().error_number != ENOENT) {
      throw_os(name_, existing.error());
    }
    // 2. A brand-new inode under the name.
    auto created = ShmSegment::create_exclusive(name_.c_str(), options.mode);
    if (!created) {
      if (created.error().error_number == EEXIST) continue;  // raced with another creator: re-inspect
      throw_os(name_, created.error());
    }
    auto locked = created->try_lock_byte(kProducerLockByte);
    if (!locked) throw_os(name_, locked.error());
    if (!*locked) {
      throw ChannelConflictError("ipc channel '" + name_ +
                                 "': another producer took the segment over while this one was starting");
    }
    segment_ = std::move(*created);
    break;
  }

  if (auto r = segment_.set_mode(options.mode); !r) throw_os(name_, r.error());
  if (gid) {
    if (auto r = segment_.set_group(*gid); !r) throw_os(name_, r.error());
  }
  if (auto r = segment_.resize(segment_size); !r) throw_os(name_, r.error());
  if (auto r = segment_.map(segment_size); !r) throw_os(name_, r.error());

  // The region is all zeros (fresh ftruncate): sequence 0, head = tail = 0.
  ChannelHeader& h = header();
  h.header_version = kChannelHeaderVersion;
  h.kind = static_cast<std::uint32_t>(layout.kind);
  h.payload_type_id = layout.type_id;
  h.payload_layout_version = layout.layout_version;
  h.payload_size = layout.payload_size;
  h.payload_align = layout.payload_align;
  h.ring_capacity = ring_capacity;
  h.segment_size = segment_size;
  h.region_offset = kHeaderSize;
  h.generation = previous.generation + 1;
  h.producer_pid = static_cast<std::int32_t>(getpid());
  h.producer_start_mono_ns = monotonic_now_ns();
  h.producer_start_real_ns = realtime_now_ns();
  std::strncpy(h.name, name_.c_str(), sizeof(h.name) - 1);
  store(h.heartbeat_ns, options.clock(), std::memory_order_relaxed);
  // Publish: a reader that acquires kChannelMagic sees every field above.
  store(h.magic, kChannelMagic, std::memory_order_release);

  // 3. Tell readers of the old segment to switch now.
  if (previous.ours) {
    auto& old_header = *reinterpret_cast<ChannelHeader*>(old.data());
    store(old_header.superseded, std::uint32_t{1}, std::memory_order_release);
  }
  // `old` goes out of scope: unmapped, closed, its lock released.
}

ProducerSegment::~ProducerSegment() {
  if (!segment_.is_mapped()) return;  // moved from
  store(header().closed, std::uint32_t{1}, std::memory_order_release);
  if (unlink_on_close_) {
    // Only if the name is still ours: never remove a successor's segment.
    if (auto current = ShmSegment::open(name_.c_str(), ShmSegment::Access::kReadOnly)) {
      if (current->id() == segment_.id()) shm_unlink(name_.c_str());
    }
  }
}

void ProducerSegment::beat(std::int64_t now_ns) const noexcept {
  store(header().heartbeat_ns, now_ns, std::memory_order_relaxed);
}

void ProducerSegment::count_write() const noexcept {
  store(header().writes, load(header().writes, std::memory_order_relaxed) + 1, std::memory_order_relaxed);
}

}  // namespace softgrasp::ipc
