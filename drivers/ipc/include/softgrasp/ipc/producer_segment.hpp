#pragma once
// The producer's side of any channel: creates the segment, publishes the
// header, keeps the heartbeat, and marks the segment closed on shutdown.
//
// Start-up replaces whatever is under the name (docs/ipc.md, "Restart"):
//  1. open the old segment, if any, and take its producer lock (an OFD lock
//     on byte 0). If a live process holds it -> ChannelConflictError: one
//     producer per channel, always.
//  2. read the old generation, shm_unlink the name, create a new segment
//     (O_EXCL), take its producer lock, set mode/group, size it, map it,
//     fill the header and publish magic with a release store.
//  3. set `superseded` in the old header, so readers still mapping it
//     switch at their next read instead of waiting for staleness.
// Readers never see a half-initialised header: they check magic (acquire)
// first and treat 0 as "absent".

#include <cstdint>
#include <string>

#include "softgrasp/core/error.hpp"
#include "softgrasp/ipc/channel_header.hpp"
#include "softgrasp/ipc/channel_options.hpp"
#include "softgrasp/ipc/shm_segment.hpp"

namespace softgrasp::ipc {

class ProducerSegment {
 public:
  /// Throws core::InputError (bad name or group), ChannelConflictError (another
  /// live producer), SystemError (an OS call failed).
  ProducerSegment(const WriterOptions& options, const ExpectedLayout& layout, std::uint32_t ring_capacity);
  ~ProducerSegment();
  ProducerSegment(const ProducerSegment&) = delete;
  ProducerSegment& operator=(const ProducerSegment&) = delete;
  ProducerSegment(ProducerSegment&&) noexcept = default;
  ProducerSegment& operator=(ProducerSegment&&) noexcept = delete;

  [[nodiscard]] ChannelHeader& header() const noexcept {
    return *reinterpret_cast<ChannelHeader*>(segment_.data());
  }
  [[nodiscard]] std::byte* region() const noexcept { return segment_.data() + kHeaderSize; }

  /// heartbeat_ns = now (relaxed: it is a standalone value).
  void beat(std::int64_t now_ns) const noexcept;
  /// writes += 1 (relaxed, informational).
  void count_write() const noexcept;

  [[nodiscard]] const std::string& name() const noexcept { return name_; }
  [[nodiscard]] std::uint64_t generation() const noexcept { return header().generation; }
  [[nodiscard]] FileId id() const noexcept { return segment_.id(); }

 private:
  std::string name_;
  ShmSegment segment_;
  bool unlink_on_close_ = false;
};

}  // namespace softgrasp::ipc
