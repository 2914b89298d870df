#pragma once
// The versioned header at offset 0 of every channel segment (docs/ipc.md has
// the table). 256 bytes, three cache lines' worth of roles:
//
//   [  0,128) identity  written by the producer before it publishes `magic`
//                       (release store); immutable afterwards. A reader reads
//                       these only after an acquire load of `magic` returned
//                       kChannelMagic, so plain reads are race-free.
//   [128,192) liveness  heartbeat, closed, superseded, write count: atomics,
//                       on their own line so the reader's per-tick heartbeat
//                       load does not share a line with anything else.
//   [192,256) name      informational copy of the segment name.
//
// The first 16 bytes (magic, header_version, kind) are frozen for all future
// versions, so any reader can tell "not ours" from "ours but a version I do
// not know".

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

namespace softgrasp::ipc {

/// "SGIPCHDR" as little-endian bytes.
inline constexpr std::uint64_t kChannelMagic = 0x5244484350494753ULL;
/// Bumped on any change to ChannelHeader or to a region layout
/// (seqlock_slot.hpp, spsc_ring.hpp). Readers refuse other versions.
inline constexpr std::uint32_t kChannelHeaderVersion = 1;
inline constexpr std::size_t kHeaderSize = 256;
inline constexpr std::size_t kCacheLine = 64;
/// Upper bound on a payload; larger would be a configuration mistake.
inline constexpr std::uint64_t kMaxPayloadSize = 16u << 20;

/// OFD lock bytes (ShmSegment::try_lock_byte) that enforce the roles.
inline constexpr long kProducerLockByte = 0;
inline constexpr long kConsumerLockByte = 1;

enum class ChannelKind : std::uint32_t {
  kLatestValue = 1,  ///< seqlock slot, any number of readers
  kSpscRing = 2,     ///< bounded FIFO, one consumer
};

struct ChannelHeader {
  // --- identity (immutable once magic is published) ---
  std::uint64_t magic;                   ///< kChannelMagic, stored last with release
  std::uint32_t header_version;          ///< kChannelHeaderVersion
  std::uint32_t kind;                    ///< ChannelKind
  std::uint32_t payload_type_id;         ///< T::kTypeId
  std::uint32_t payload_layout_version;  ///< T::kLayoutVersion
  std::uint64_t payload_size;            ///< sizeof(T) [bytes]
  std::uint32_t payload_align;           ///< alignof(T) [bytes]
  std::uint32_t ring_capacity;           ///< entries (power of two); 0 for latest-value
  std::uint64_t segment_size;            ///< whole segment [bytes]
  std::uint64_t region_offset;           ///< start of the slot/ring region [bytes] (= kHeaderSize)
  std::uint64_t generation;              ///< 1 for the first producer of this name, +1 per restart
  std::int32_t producer_pid;             ///< getpid() of the producer
  std::uint32_t reserved0;
  std::int64_t producer_start_mono_ns;  ///< CLOCK_MONOTONIC [ns] when the producer created the segment
  std::int64_t producer_start_real_ns;  ///< CLOCK_REALTIME [ns], same instant, for humans
  std::uint64_t reserved1[5];
  // --- liveness (atomics, producer-written) ---
  std::int64_t heartbeat_ns;  ///< producer clock [ns] at its last write() or heartbeat()
  std::uint32_t closed;       ///< 1 once the producer shut down cleanly
  std::uint32_t superseded;   ///< 1 once a restarted producer replaced this segment under the name
  std::uint64_t writes;       ///< completed writes (latest-value) / accepted pushes (ring)
  std::uint64_t reserved2[5];
  // --- informational ---
  char name[64];  ///< segment name, NUL-terminated (truncated if longer)
};

static_assert(sizeof(ChannelHeader) == kHeaderSize);
static_assert(offsetof(ChannelHeader, magic) == 0);
static_assert(offsetof(ChannelHeader, header_version) == 8);
static_assert(offsetof(ChannelHeader, kind) == 12);
static_assert(offsetof(ChannelHeader, payload_type_id) == 16);
static_assert(offsetof(ChannelHeader, payload_layout_version) == 20);
static_assert(offsetof(ChannelHeader, payload_size) == 24);
static_assert(offsetof(ChannelHeader, payload_align) == 32);
static_assert(offsetof(ChannelHeader, ring_capacity) == 36);
static_assert(offsetof(ChannelHeader, segment_size) == 40);
static_assert(offsetof(ChannelHeader, region_offset) == 48);
static_assert(offsetof(ChannelHeader, generation) == 56);
static_assert(offsetof(ChannelHeader, producer_pid) == 64);
static_assert(offsetof(ChannelHeader, producer_start_mono_ns) == 72);
static_assert(offsetof(ChannelHeader, producer_start_real_ns) == 80);
static_assert(offsetof(ChannelHeader, heartbeat_ns) == 128);
static_assert(offsetof(ChannelHeader, closed) == 136);
static_assert(offsetof(ChannelHeader, superseded) == 140);
static_assert(offsetof(ChannelHeader, writes) == 144);
static_assert(offsetof(ChannelHeader, name) == 192);

/// What a reader expects to find; built from the payload type
/// (payload_traits.hpp).
struct ExpectedLayout {
  ChannelKind kind = ChannelKind::kLatestValue;
  std::uint32_t type_id = 0;
  std::uint32_t layout_version = 0;
  std::uint64_t payload_size = 0;
  std::uint32_t payload_align = 0;
};

/// The header fields a reader validates, in the order it checks them.
enum class HeaderField : std::uint8_t {
  kMagic,
  kHeaderVersion,
  kKind,
  kPayloadTypeId,
  kPayloadLayoutVersion,
  kPayloadSize,
  kPayloadAlign,
  kRingCapacity,
  kRegionOffset,
  kSegmentSize,
  /// Not a header field: what is under the name is not a regular file (a
  /// directory, FIFO, symbolic link...); expected/found are S_IFMT bits.
  kFileType,
  /// Not a header field: a file shorter than the header, or one whose magic
  /// was never published, that stayed so past the producers' start-up grace
  /// (junk, or a producer that died while starting); found = its size.
  kUnpublished,
};

/// "magic", "header_version", "payload_type_id", ... (the field's name).
[[nodiscard]] std::string_view field_name(HeaderField field) noexcept;

/// The first header field that does not match, with both values.
struct Incompatibility {
  HeaderField field = HeaderField::kMagic;
  std::uint64_t expected = 0;
  std::uint64_t found = 0;
};

/// "payload_layout_version: expected 1, found 2" (allocates: not for the
/// real-time path; the reader keeps the structured form).
[[nodiscard]] std::string describe(const Incompatibility& incompatibility);

/// The same text into `out` (at most `size` bytes, NUL-terminated, cut if
/// longer); returns its length. noexcept, no allocation (the loop's Health).
std::size_t describe_to(const Incompatibility& incompatibility, char* out, std::size_t size) noexcept;

/// Validates a header whose magic is non-zero (published) against the
/// expected layout and the segment's actual size. Checks, in order: magic,
/// header version, kind, type id, layout version, payload size, payload
/// alignment, then region geometry (ring capacity a power of two, region
/// offset, segment size consistent with the kind's region and <= file size).
/// noexcept and allocation-free.
[[nodiscard]] std::optional<Incompatibility> check_header(const ChannelHeader& header,
                                                          const ExpectedLayout& expected,
                                                          std::uint64_t file_size) noexcept;

/// Bytes of the region after the header for a channel of this shape.
[[nodiscard]] std::uint64_t region_size_for(ChannelKind kind, std::uint64_t payload_size,
                                            std::uint32_t payload_align,
                                            std::uint32_t ring_capacity) noexcept;

}  // namespace softgrasp::ipc
