#include "fuzz_support.hpp"

#include <cstdio>
#include <cstdlib>
#include <string>

#include "softgrasp/core/text.hpp"

namespace softgrasp::fuzz {

namespace {

/// Valid UTF-8 (RFC 3629: no overlong forms, no surrogates, at most U+10FFFF)
/// without C0/C1 control characters or DEL.
bool clean_utf8(std::string_view s) {
  std::size_t i = 0;
  while (i < s.size()) {
    const auto c = static_cast<unsigned char>(s[i]);
    if (c < 0x80) {
      if (c < 0x20 || c == 0x7f) return false;
      ++i;
      continue;
    }
    std::size_t n = 0;
    std::uint32_t cp = 0;
    if ((c & 0xe0) == 0xc0) {
      n = 1;
      cp = c & 0x1f;
    } else if ((c & 0xf0) == 0xe0) {
      n = 2;
      cp = c & 0x0f;
    } else if ((c & 0xf8) == 0xf0) {
      n = 3;
      cp = c & 0x07;
    } else {
      return false;
    }
    if (i + n >= s.size()) return false;  // truncated sequence
    for (std::size_t k = 1; k <= n; ++k) {
      const auto d = static_cast<unsigned char>(s[i + k]);
      if ((d & 0xc0) != 0x80) return false;
      cp = (cp << 6) | (d & 0x3f);
    }
    static constexpr std::uint32_t kMin[] = {0, 0x80, 0x800, 0x10000};
    if (cp < kMin[n] || cp > 0x10ffff || (cp >= 0xd800 && cp <= 0xdfff) || (cp >= 0x80 && cp < 0xa0)) {
      return false;
    }
    i += n + 1;
  }
  return true;
}

}  // namespace

void finding(std::string_view what, std::string_view message) {
  std::fprintf(stderr, "softgrasp fuzz finding: %.*s: %s\n", static_cast<int>(what.size()), what.data(),
               core::escaped(message).c_str());
  std::fflush(stderr);
  std::abort();
}

void check_message(std::string_view message, std::string_view source) {
  if (message.find(source) == std::string_view::npos)
    finding("the message does not name its source", message);
  if (!clean_utf8(message)) finding("the message holds raw bytes (control bytes or invalid UTF-8)", message);
}

}  // namespace softgrasp::fuzz
