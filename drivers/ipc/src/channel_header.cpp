#include "softgrasp/ipc/channel_header.hpp"

#include <atomic>
#include <string>

#include "softgrasp/ipc/atomic_word.hpp"
#include "softgrasp/ipc/seqlock_slot.hpp"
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
  }
  return "unknown";
}

std::string describe(const Incompatibility& incompatibility) {
  std::string m(field_name(incompatibility.field));
  const bool hex =
      incompatibility.field == HeaderField::kMagic || incompatibility.field == HeaderField::kPayloadTypeId;
  const auto num = [hex](std::uint64_t v) {
    if (!hex) return std::to_string(v);
    static constexpr char kDigits[] = "0123456789abcdef";
    std::string s;
    do {
      s.insert(s.begin(), kDigits[v & 0xF]);
      v >>= 4;
    } while (v != 0);
    return "0x" + s;
  };
  m += ": expected ";
  m += num(incompatibility.expected);
  m += ", found ";
  m += num(incompatibility.found);
  return m;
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
