#pragma once
// Self-checking payloads for the stress tests: every word is a function of
// the counter, so a copy mixing two writes (a torn read) fails intact().

#include <array>
#include <cstddef>
#include <cstdint>

namespace softgrasp::ipc::testing {

inline std::uint64_t mix(std::uint64_t n, std::uint64_t i) {
  std::uint64_t z = n * 0x9E3779B97F4A7C15ULL + i + 0x632BE59BD9B4E019ULL;  // splitmix64
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

template <std::uint32_t TypeId, std::uint32_t Version, std::size_t Words>
struct StressPayloadT {
  static constexpr std::uint32_t kTypeId = TypeId;
  static constexpr std::uint32_t kLayoutVersion = Version;

  std::uint64_t counter = 0;
  std::array<std::uint64_t, Words> words{};

  void fill(std::uint64_t n) {
    counter = n;
    for (std::size_t i = 0; i < Words; ++i) words[i] = mix(n, i);
  }
  [[nodiscard]] bool intact() const {
    for (std::size_t i = 0; i < Words; ++i) {
      if (words[i] != mix(counter, i)) return false;
    }
    return true;
  }
};

/// 2 KiB: long enough that a reader regularly overlaps a write.
using StressPayload = StressPayloadT<0x5347F001, 1, 255>;
/// Same type id, next layout version: "the writer was upgraded, the reader not".
using StressPayloadV2 = StressPayloadT<0x5347F001, 2, 255>;
/// Another type id, same size: "wrong channel name in a config".
using OtherPayload = StressPayloadT<0x5347F002, 1, 255>;
/// Same id and version as StressPayload but another size: "forgot to bump".
using StressPayloadResized = StressPayloadT<0x5347F001, 1, 127>;
/// 80 B ring message, like a GripperCommand.
using StressMessage = StressPayloadT<0x5347F003, 1, 9>;

static_assert(sizeof(StressPayload) == 2048);
static_assert(sizeof(StressMessage) == 80);

}  // namespace softgrasp::ipc::testing
