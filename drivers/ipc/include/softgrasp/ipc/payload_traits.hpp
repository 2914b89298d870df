#pragma once
// What makes a type a channel payload, checked at compile time.
//
// Payloads cross process boundaries as raw bytes, so they must be trivially
// copyable (no pointers, no owning members, no virtuals) and standard layout
// (offsets that mean the same in every process built from the same header).
// Each payload names itself with kTypeId (unique, never reused) and
// kLayoutVersion (bumped on any change to its fields, their types, order or
// units); readers compare both, plus size and alignment, against the
// producer's header.

#include <concepts>
#include <cstdint>
#include <type_traits>

#include "softgrasp/ipc/channel_header.hpp"

namespace softgrasp::ipc {

template <class T>
concept ChannelPayload = requires {
  { T::kTypeId } -> std::convertible_to<std::uint32_t>;
  { T::kLayoutVersion } -> std::convertible_to<std::uint32_t>;
};

/// Instantiating this checks every rule with a readable message.
template <class T>
struct PayloadTraits {
  static_assert(ChannelPayload<T>, "a channel payload declares static constexpr kTypeId and kLayoutVersion");
  static_assert(std::is_trivially_copyable_v<T>,
                "channel payloads are copied as raw words between processes: no pointers, "
                "no owning members, no virtual functions");
  static_assert(std::is_standard_layout_v<T>,
                "channel payloads need standard layout so offsets are portable");
  static_assert(T::kTypeId != 0, "kTypeId 0 is reserved");
  static_assert(alignof(T) <= kCacheLine, "payload alignment above a cache line is not supported");
  static_assert(sizeof(T) <= kMaxPayloadSize, "payload too large for a channel");

  static constexpr ExpectedLayout layout(ChannelKind kind) noexcept {
    return ExpectedLayout{kind, static_cast<std::uint32_t>(T::kTypeId),
                          static_cast<std::uint32_t>(T::kLayoutVersion), sizeof(T),
                          static_cast<std::uint32_t>(alignof(T))};
  }
};

}  // namespace softgrasp::ipc
