#pragma once
// Small helpers for tools and tests that print or fill samples: bounded
// text, enum names, request ids. Not for the loop thread (std::string).

#include <chrono>
#include <cstdint>
#include <string_view>

#include "softgrasp/messages/samples.hpp"

namespace softgrasp::dds {

/// Copies `s` into `t`, cut to kMaxTextLength - 1 bytes, NUL-terminated.
inline void set_text(messages::BoundedText& t, std::string_view s) noexcept {
  t.chars = {};
  s.substr(0, t.chars.size() - 1).copy(t.chars.data(), t.chars.size() - 1);
}
/// The text up to its NUL (or the whole array if a writer left none).
[[nodiscard]] inline std::string_view text_of(const messages::BoundedText& t) noexcept {
  std::string_view v(t.chars.data(), t.chars.size());
  return v.substr(0, v.find('\0'));
}

/// "idle", "planned", ..., "fault"; "?" out of range.
[[nodiscard]] std::string_view mode_name(messages::Mode m) noexcept;
/// "OK", "WARNING", "ERROR", "STALE"; "?" out of range.
[[nodiscard]] std::string_view health_name(messages::HealthState s) noexcept;
/// "plan", "start", ..., "reset"; "?" out of range.
[[nodiscard]] std::string_view command_name(messages::CommandKind k) noexcept;

/// Unique enough across the tools of one cell: the pid in the high bits, a
/// monotonic-clock tick below (no two requests of one process share it).
[[nodiscard]] std::uint64_t new_request_id() noexcept;

/// Seconds (negative: 0) as a duration for the timeouts of Reader/Writer.
[[nodiscard]] inline std::chrono::nanoseconds seconds(double s) noexcept {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::duration<double>(s > 0 ? s : 0));
}

}  // namespace softgrasp::dds
