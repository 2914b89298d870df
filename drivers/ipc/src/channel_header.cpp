#include "softgrasp/ipc/channel_header.hpp"

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <string>

#include "softgrasp/ipc/atomic_word.hpp"
#include "softgrasp/ipc/seqlock_slot.hpp"
#include "softgrasp/ipc/shm_segment.hpp"
#include "softgrasp/ipc/spsc_ring.hpp"

namespace softgrasp::ipc {

std::string_view field_name(HeaderField field) noexcept {
  switch (field) {
    case HeaderField::kMagic:
      return "magic";
    case HeaderField::kHeaderVersion:
      return "header_version";
    case HeaderField::kKind:
      return "kind";
    case HeaderField::kPayloadTypeId:
      return "payload_type_id";
    case HeaderField::kPayloadLayoutVersion:
      return "payload_layout_version";
    case HeaderField::kPayloadSize:
      return "payload_size";
    case HeaderField::kPayloadAlign:
      return "payload_align";
    case HeaderField::kRingCapacity:
      return "ring_capacity";
    case HeaderField::kRegionOffset:
      return "region_offset";
    case HeaderField::kSegmentSize:
      return "segment_size";
    case HeaderField::kFileType:
      return "file_type";
    case HeaderField::kUnpublished:
      return "header";
  }
  return "unknown";
}

std::size_t describe_to(const Incompatibility& incompatibility, char* out, std::size_t size) noexcept {
  if (size == 0) return 0;
  const std::string_view field = field_name(incompatibility.field);
  const auto e = static_cast<unsigned long long>(incompatibility.expected);
  const auto f = static_cast<unsigned long long>(incompatibility.found);
  int n = 0;
  switch (incompatibility.field) {
    case HeaderField::kFileType:
      n = std::snprintf(out, size, "not a shared-memory segment: expected %s, found %s",
                        file_type_name(static_cast<mode_t>(e)), file_type_name(static_cast<mode_t>(f)));
      break;
    case HeaderField::kUnpublished:
      n = std::snprintf(out, size,
                        "no channel header was ever published (a file of %llu bytes; the header is %llu): "
                        "junk, or a producer that died while starting",
                        f, e);
      break;
    case HeaderField::kMagic:
    case HeaderField::kPayloadTypeId:
      n = std::snprintf(out, size, "%.*s: expected 0x%llx, found 0x%llx", static_cast<int>(field.size()),
                        field.data(), e, f);
      break;
    default:
      n = std::snprintf(out, size, "%.*s: expected %llu, found %llu", static_cast<int>(field.size()),
                        field.data(), e, f);
      break;
  }
  if (n < 0) {
    out[0] = '\0';
    return 0;
  }
  return std::min(static_cast<std::size_t>(n), size - 1);
}

std::string describe(const Incompatibility& incompatibility) {
  char text[256];
  const std::size_t n = describe_to(incompatibility, text, sizeof(text));
  return std::string(text, n);
}

std::uint64_t region_size_for(ChannelKind kind, std::uint64_t payload_size, std::uint32_t payload_align,
                              std::uint32_t ring_capacity) noexcept {
  switch (kind) {
    case ChannelKind::kLatestValue:
      return SeqlockLayout::region_size(payload_size);
    case ChannelKind::kSpscRing:
      return RingLayout::region_size(ring_capacity, payload_size, payload_align);
  }
  return 0;
}

std::optional<Incompatibility> check_header(const ChannelHeader& h, const ExpectedLayout& e,
                                            std::uint64_t file_size) noexcept {
  // magic first with acquire: it orders every identity field read below
  // after the producer's initialisation of them.
  const std::uint64_t magic = detail::load(h.magic, std::memory_order_acquire);
  const auto mismatch = [](HeaderField f, std::uint64_t expected,
                           std::uint64_t found) -> std::optional<Incompatibility> {
    if (expected == found) return std::nullopt;
    return Incompatibility{f, expected, found};
  };
  if (auto m = mismatch(HeaderField::kMagic, kChannelMagic, magic)) return m;
  if (auto m = mismatch(HeaderField::kHeaderVersion, kChannelHeaderVersion, h.header_version)) return m;
  if (auto m = mismatch(HeaderField::kKind, static_cast<std::uint32_t>(e.kind), h.kind)) return m;
  if (auto m = mismatch(HeaderField::kPayloadTypeId, e.type_id, h.payload_type_id)) return m;
  if (auto m = mismatch(HeaderField::kPayloadLayoutVersion, e.layout_version, h.payload_layout_version))
    return m;
  if (auto m = mismatch(HeaderField::kPayloadSize, e.payload_size, h.payload_size)) return m;
  if (auto m = mismatch(HeaderField::kPayloadAlign, e.payload_align, h.payload_align)) return m;
  if (e.kind == ChannelKind::kSpscRing) {
    if (!RingLayout::valid_capacity(h.ring_capacity)) {
      // "expected" is not a single value here: report the nearest power of two.
      std::uint64_t p = 1;
      while (p < h.ring_capacity && p < RingLayout::kMaxCapacity) p <<= 1;
      return Incompatibility{HeaderField::kRingCapacity, p, h.ring_capacity};
    }
  } else if (auto m = mismatch(HeaderField::kRingCapacity, 0, h.ring_capacity)) {
    return m;
  }
  if (auto m = mismatch(HeaderField::kRegionOffset, kHeaderSize, h.region_offset)) return m;
  const std::uint64_t segment_size =
      kHeaderSize + region_size_for(e.kind, e.payload_size, e.payload_align, h.ring_capacity);
  if (auto m = mismatch(HeaderField::kSegmentSize, segment_size, h.segment_size)) return m;
  // The file must really be that large, or touching the region would SIGBUS.
  if (file_size < segment_size) return Incompatibility{HeaderField::kSegmentSize, segment_size, file_size};
  return std::nullopt;
}

}  // namespace softgrasp::ipc
