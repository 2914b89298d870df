#pragma once
// printf-style formatting into a messages::BoundedText without allocating:
// the reason texts of mode transitions and replies are written on the loop
// thread. Truncates at kMaxTextLength - 1 bytes (always NUL-terminated).

#include <string_view>

#include "softgrasp/messages/samples.hpp"

namespace softgrasp::loop {

/// Formats into `text` (vsnprintf into the fixed array; no heap).
void set_text(messages::BoundedText& text, const char* format, ...) noexcept
    __attribute__((format(printf, 2, 3)));

/// The text as a view (up to the NUL).
[[nodiscard]] std::string_view view(const messages::BoundedText& text) noexcept;

[[nodiscard]] const char* to_string(messages::Mode mode) noexcept;
[[nodiscard]] const char* to_string(messages::CommandKind kind) noexcept;

}  // namespace softgrasp::loop
