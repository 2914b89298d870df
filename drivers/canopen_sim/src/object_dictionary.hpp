#pragma once
// The simulated drive's object dictionary: a small, fixed table of typed
// entries (index, sub-index, size, access, PDO mappability), each pointing
// at the member of the drive that holds its value. Built once at
// construction; lookups and value copies allocate nothing.
//
// Values are kept in host order and copied to and from the bus's
// little-endian bytes; the static_assert below pins the host to that order.

#include <bit>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <span>
#include <type_traits>
#include <vector>

namespace softgrasp::canopen_sim {

static_assert(std::endian::native == std::endian::little,
              "object values are copied as little-endian bytes (CiA 301 §7.1.2)");

enum class Access : std::uint8_t {
  kRo,  ///< read only (written by the drive itself)
  kRw,
  kWo,  ///< write only
};

/// Which PDOs may map an entry.
enum class Mappable : std::uint8_t { kNo, kRpdo, kTpdo };

struct ObjectEntry {
  std::uint16_t index = 0;
  std::uint8_t sub = 0;
  Access access = Access::kRo;
  Mappable mappable = Mappable::kNo;
  /// Bytes of a fixed-size value (1, 2, 4); 0 for a variable-length string/domain.
  std::uint8_t size = 0;
  void* data = nullptr;
  /// Variable-length entries: the buffer's size and the current length. [bytes]
  std::size_t capacity = 0;
  std::size_t* length = nullptr;

  [[nodiscard]] bool variable() const noexcept { return size == 0; }
  [[nodiscard]] std::size_t current_size() const noexcept { return variable() ? *length : size; }
  /// A PDO mapping entry for this object: index << 16 | sub << 8 | bits.
  [[nodiscard]] std::uint32_t mapping_word() const noexcept {
    return static_cast<std::uint32_t>(index) << 16 | static_cast<std::uint32_t>(sub) << 8 |
           static_cast<std::uint32_t>(size) * 8U;
  }
};

class ObjectDictionary {
 public:
  /// The largest value any entry holds (the SDO server's transfer buffers). [bytes]
  static constexpr std::size_t kMaxValueBytes = 64;

  /// Adds a fixed-size entry over `value` (setup only).
  template <typename T>
  void add(std::uint16_t index, std::uint8_t sub, Access access, T& value,
           Mappable mappable = Mappable::kNo) {
    static_assert(std::is_integral_v<T> && (sizeof(T) == 1 || sizeof(T) == 2 || sizeof(T) == 4));
    add_entry(
        ObjectEntry{index, sub, access, mappable, static_cast<std::uint8_t>(sizeof(T)), &value, 0, nullptr});
  }
  /// Adds a variable-length entry (VISIBLE_STRING / DOMAIN) over a buffer (setup only).
  void add_variable(std::uint16_t index, std::uint8_t sub, Access access, std::span<std::uint8_t> buffer,
                    std::size_t& length);
  /// Sorts the table for lookups; call once after the last add.
  void seal();

  [[nodiscard]] const ObjectEntry* find(std::uint16_t index, std::uint8_t sub) const noexcept;
  [[nodiscard]] bool has_index(std::uint16_t index) const noexcept;

  /// Copies the value's bytes (little-endian) into `out`; returns their number.
  static std::size_t read(const ObjectEntry& entry, std::span<std::uint8_t> out) noexcept;
  /// The value zero-extended to 64 bits (fixed-size entries).
  [[nodiscard]] static std::uint64_t read_unsigned(const ObjectEntry& entry) noexcept;
  /// Stores `bytes` (the caller checked access and size).
  static void store(const ObjectEntry& entry, std::span<const std::uint8_t> bytes) noexcept;

 private:
  void add_entry(const ObjectEntry& entry);
  std::vector<ObjectEntry> entries_;
};

/// `value` as `n` little-endian bytes at `out`.
inline void put_le(std::uint8_t* out, std::uint64_t value, std::size_t n) noexcept {
  for (std::size_t i = 0; i < n; ++i) out[i] = static_cast<std::uint8_t>(value >> (8 * i));
}
/// `n` little-endian bytes at `in`.
[[nodiscard]] inline std::uint64_t get_le(const std::uint8_t* in, std::size_t n) noexcept {
  std::uint64_t value = 0;
  for (std::size_t i = 0; i < n; ++i) value |= static_cast<std::uint64_t>(in[i]) << (8 * i);
  return value;
}

}  // namespace softgrasp::canopen_sim
