#pragma once
// Atomic access to plain integers that live in shared memory.
//
// The header and slots are plain standard-layout structs (so offsets are
// fixed and documented), and every concurrent access goes through
// std::atomic_ref. Only 4- and 8-byte lock-free atomics are used: they are
// address-free, hence valid across processes mapping the same pages, and on
// x86-64 a load is a plain MOV, so loads also work on read-only (PROT_READ)
// mappings. (A 16-byte atomic load would be a LOCK CMPXCHG16B, a write, and
// would fault there; we never use one.)
//
// Payloads are copied as a sequence of relaxed atomic 8-byte words: with
// that, the seqlock is free of data races in the C++ memory model even while
// a reader overlaps a writer (Boehm, "Can seqlocks get along with
// programming language memory models?", MSPC 2012).

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <cstring>

namespace softgrasp::ipc::detail {

static_assert(std::atomic_ref<std::uint64_t>::is_always_lock_free, "shared-memory words must be lock-free");
static_assert(std::atomic_ref<std::int64_t>::is_always_lock_free, "shared-memory words must be lock-free");
static_assert(std::atomic_ref<std::uint32_t>::is_always_lock_free, "shared-memory words must be lock-free");

// const_cast: std::atomic_ref<const T> only arrives in C++26; a load does not
// write, so this is sound even on a read-only mapping (see above).
template <class T>
[[nodiscard]] inline T load(const T& word, std::memory_order order) noexcept {
  return std::atomic_ref<T>(const_cast<T&>(word)).load(order);
}

template <class T>
inline void store(T& word, T value, std::memory_order order) noexcept {
  std::atomic_ref<T>(word).store(value, order);
}

/// Copies `bytes` from private memory into shared 8-byte words with atomic
/// stores of `order` (relaxed in the seqlock; release in its TSan form,
/// seqlock_slot.cpp). The last word is zero-padded when bytes % 8 != 0.
inline void store_words(std::uint64_t* dst, const std::byte* src, std::size_t bytes,
                        std::memory_order order = std::memory_order_relaxed) noexcept {
  const std::size_t full = bytes / 8;
  for (std::size_t i = 0; i < full; ++i) {
    std::uint64_t w;
    std::memcpy(&w, src + 8 * i, 8);
    store(dst[i], w, order);
  }
  if (const std::size_t rest = bytes % 8; rest != 0) {
    std::uint64_t w = 0;
    std::memcpy(&w, src + 8 * full, rest);
    store(dst[full], w, order);
  }
}

/// Copies `bytes` out of shared 8-byte words into private memory with
/// atomic loads of `order` (relaxed, or acquire in the seqlock's TSan form).
/// The destination may receive a torn mix of two writes; the seqlock's
/// second sequence check decides whether it is kept.
inline void load_words(std::byte* dst, const std::uint64_t* src, std::size_t bytes,
                       std::memory_order order = std::memory_order_relaxed) noexcept {
  const std::size_t full = bytes / 8;
  for (std::size_t i = 0; i < full; ++i) {
    const std::uint64_t w = load(src[i], order);
    std::memcpy(dst + 8 * i, &w, 8);
  }
  if (const std::size_t rest = bytes % 8; rest != 0) {
    const std::uint64_t w = load(src[full], order);
    std::memcpy(dst + 8 * full, &w, rest);
  }
}

[[nodiscard]] constexpr std::size_t round_up(std::size_t value, std::size_t multiple) noexcept {
  return (value + multiple - 1) / multiple * multiple;
}

/// Spin-wait hint between seqlock attempts (PAUSE on x86): lets a writer on
/// the sibling core finish without the reader hammering the cache line.
inline void cpu_relax() noexcept {
#if defined(__x86_64__) || defined(__i386__)
  __builtin_ia32_pause();
#elif defined(__aarch64__)
  asm volatile("yield" ::: "memory");
#endif
}

}  // namespace softgrasp::ipc::detail
