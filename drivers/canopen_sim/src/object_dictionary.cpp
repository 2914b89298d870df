#include "object_dictionary.hpp"

#include <algorithm>
#include <string>

#include "softgrasp/core/error.hpp"

namespace softgrasp::canopen_sim {
namespace {

bool key_less(const ObjectEntry& a, const ObjectEntry& b) noexcept {
  return a.index != b.index ? a.index < b.index : a.sub < b.sub;
}

}  // namespace

void ObjectDictionary::add_variable(std::uint16_t index, std::uint8_t sub, Access access,
                                    std::span<std::uint8_t> buffer, std::size_t& length) {
  if (buffer.size() > kMaxValueBytes) {
    throw core::InputError("simulated drive: object " + std::to_string(index) + " holds more than " +
                           std::to_string(kMaxValueBytes) + " bytes");
  }
  add_entry(ObjectEntry{index, sub, access, Mappable::kNo, 0, buffer.data(), buffer.size(), &length});
}

void ObjectDictionary::add_entry(const ObjectEntry& entry) { entries_.push_back(entry); }

void ObjectDictionary::seal() {
  std::sort(entries_.begin(), entries_.end(), key_less);
  const auto dup = std::adjacent_find(entries_.begin(), entries_.end(), [](const auto& a, const auto& b) {
    return a.index == b.index && a.sub == b.sub;
  });
  if (dup != entries_.end()) {
    throw core::InputError("simulated drive: object " + std::to_string(dup->index) + " sub " +
                           std::to_string(dup->sub) + " defined twice");
  }
}

const ObjectEntry* ObjectDictionary::find(std::uint16_t index, std::uint8_t sub) const noexcept {
  const ObjectEntry key{index, sub};
  const auto it = std::lower_bound(entries_.begin(), entries_.end(), key, key_less);
  if (it == entries_.end() || it->index != index || it->sub != sub) return nullptr;
  return &*it;
}

bool ObjectDictionary::has_index(std::uint16_t index) const noexcept {
  const ObjectEntry key{index, 0};
  const auto it = std::lower_bound(entries_.begin(), entries_.end(), key, key_less);
  return it != entries_.end() && it->index == index;
}

std::size_t ObjectDictionary::read(const ObjectEntry& entry, std::span<std::uint8_t> out) noexcept {
  const std::size_t n = std::min(entry.current_size(), out.size());
  std::memcpy(out.data(), entry.data, n);
  return n;
}

std::uint64_t ObjectDictionary::read_unsigned(const ObjectEntry& entry) noexcept {
  std::uint8_t bytes[8] = {};
  const std::size_t n = read(entry, bytes);
  return get_le(bytes, n);
}

void ObjectDictionary::store(const ObjectEntry& entry, std::span<const std::uint8_t> bytes) noexcept {
  if (entry.variable()) {
    const std::size_t n = std::min(bytes.size(), entry.capacity);
    std::memcpy(entry.data, bytes.data(), n);
    *entry.length = n;
    return;
  }
  std::memcpy(entry.data, bytes.data(), std::min<std::size_t>(bytes.size(), entry.size));
}

}  // namespace softgrasp::canopen_sim
